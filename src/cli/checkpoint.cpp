// Checkpoints of long runs (checkpoint.hpp).
#include "checkpoint.hpp"

#include <cstdio>

#include "apx/error.hpp"
#include "apx/files.hpp"
#include "apx/hash.hpp"
#include "apx/json_input.hpp"

namespace apx::cli {

std::string fingerprint(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a's offset basis
  for (unsigned char c : text) h = hash::fnv_step(h, c);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

void save_checkpoint(const std::string& file, const std::string& command, const nlohmann::json& inputs,
                     const nlohmann::json& state) {
  nlohmann::json j = {{"format", "apx-checkpoint/1"}, {"command", command}, {"inputs", inputs}, {"state", state}};
  write_file_whole(file, j.dump() + "\n", "the checkpoint");
}

nlohmann::json load_checkpoint(const std::string& file, const std::string& command, const nlohmann::json& inputs) {
  // read with the standard parser: the checkpoint's numbers are apx's own (exact decimals as strings)
  const nlohmann::json j = nlohmann::json::parse(read_text_file(file, "checkpoint"), nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("format", "") != "apx-checkpoint/1" || !j.contains("state") ||
      !j.contains("inputs") || !j["inputs"].is_object())
    throw InputError(file, "", "is not an apx checkpoint (apx-checkpoint/1)", "give the file a --checkpoint run wrote");
  if (j.value("command", "") != command)
    throw InputError(file, "/command", "is a checkpoint of apx " + j.value("command", std::string("?")) + ", not apx " + command,
                     "resume it with the command that wrote it");
  // every input that differs, named (the model and the initial logits often differ together)
  std::string names, details;
  for (const auto& item : inputs.items()) {
    const auto& saved = j["inputs"];
    if (saved.contains(item.key()) && saved[item.key()] == item.value()) continue;
    names += (names.empty() ? "" : ", ") + item.key();
    details += (details.empty() ? "" : "; ") + item.key() + ": " +
               (saved.contains(item.key()) ? saved[item.key()].dump() : std::string("none")) + ", this run " +
               item.value().dump();
  }
  if (!names.empty())
    throw InputError(file, "/inputs", "was written by a run with another " + names + " (" + details + ")",
                     "resume with the same inputs and options, or start afresh without --resume");
  return j["state"];
}

}  // namespace apx::cli
