// Checkpoints of long runs (checkpoint.hpp).
#include "checkpoint.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "apx/common/error.hpp"
#include "apx/common/files.hpp"
#include "apx/common/hash.hpp"
#include "apx/common/json_input.hpp"

namespace apx::cli {

std::string fingerprint(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a's offset basis
  for (unsigned char c : text) h = hash::fnv_step(h, c);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string checkpoint_double(double x) {
  char text[40];
  std::snprintf(text, sizeof text, "%a", x);
  return text;
}

double read_checkpoint_double(const nlohmann::json& value, const std::string& file, const std::string& where) {
  if (value.is_string()) {
    const std::string& text = value.get_ref<const std::string&>();
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);  // hexadecimal: exact; an exact decimal: correctly rounded
    if (!text.empty() && end == text.c_str() + text.size()) return x;
  }
  throw InputError(file, where, "is not a number this checkpoint format writes", "start afresh without --resume");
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

void add_checkpoint_options(CLI::App* cmd, CheckpointArgs& a, const std::string& unit, const std::string& note,
                            const std::string& when) {
  cmd->add_option("--checkpoint", a.file,
                  "record the completed " + unit + " in FILE (whole, " + when + "), so that --resume can continue the run");
  cmd->add_flag("--resume", a.resume,
                "continue from --checkpoint FILE, with the output of the uninterrupted run" + note +
                    "; refused when the model, another input or an option differs");
}

Checkpoint::Checkpoint(const CheckpointArgs& a, std::string command, nlohmann::json inputs)
    : file_(a.file), command_(std::move(command)), inputs_(std::move(inputs)) {
  if (a.resume && file_.empty())
    throw InputError("", "--resume", "needs --checkpoint FILE", "name the checkpoint the interrupted run wrote");
  if (!file_.empty()) check_writable(file_, "the checkpoint");
  if (a.resume) state_ = load_checkpoint(file_, command_, inputs_);
}

void Checkpoint::tell_interrupted(const std::string& done) const {
  if (enabled()) std::cerr << "apx " << command_ << ": " << done << " recorded in " << file_ << "; --resume continues\n";
}

LevelCheckpoints::LevelCheckpoints(const CheckpointArgs& a, std::string command, nlohmann::json inputs)
    : checkpoint_(a, std::move(command), inputs), tag_(fingerprint(inputs.dump())), resume_(a.resume) {
  if (!checkpoint_.enabled()) return;
  for (const char* pass : {".lower", ".upper", ".double"}) check_writable(checkpoint_.file() + pass, "the checkpoint");
  if (const nlohmann::json& saved = checkpoint_.state(); saved.is_object() && saved.contains("built") && saved["built"].is_object())
    for (const auto& item : saved["built"].items())
      if (item.value().is_number_integer()) built_[item.key()] = item.value().get<int>();
  checkpoint_.save([&] { return state(); }, true);  // the inputs, before the first level
}

nlohmann::json LevelCheckpoints::state() const {
  nlohmann::json built = nlohmann::json::object();
  for (const auto& [pass, n] : built_) built[pass] = n;
  return {{"built", built}, {"levels", levels_}};
}

LevelCheckpoint LevelCheckpoints::engine() {
  LevelCheckpoint c;
  if (!checkpoint_.enabled()) return c;
  c.file = checkpoint_.file();
  c.tag = tag_;
  c.resume = resume_;
  c.on_saved = [this](const std::string& pass, int built, int levels) {
    const std::lock_guard<std::mutex> lock(mutex_);
    built_[pass] = built;
    levels_ = levels;
    checkpoint_.save([&] { return state(); }, true);
  };
  return c;
}

void LevelCheckpoints::interrupted() {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::string done;
  for (const auto& [pass, n] : built_)
    done += (done.empty() ? "" : ", ") + std::to_string(n) + (levels_ > 0 ? " of " + std::to_string(levels_) : "") +
            " levels of the " + pass + " pass";
  checkpoint_.save_interrupted([&] { return state(); }, done.empty() ? "no level yet" : done);
}

}  // namespace apx::cli
