// Checkpoints of long runs (--checkpoint FILE, --resume): the units completed so far, recorded
// whole (write_file_whole) after each unit, with fingerprints of every input, so that a resumed
// run continues the same computation and a checkpoint of another one is refused by name.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace apx::cli {

// FNV-1a (64 bits) of a text, as 16 hex digits: an input's fingerprint (a check against
// resuming with the wrong input, not a cryptographic hash).
std::string fingerprint(const std::string& text);

// Writes {"format": "apx-checkpoint/1", "command", "inputs", "state"} to `file`, whole.
void save_checkpoint(const std::string& file, const std::string& command, const nlohmann::json& inputs,
                     const nlohmann::json& state);

// The state of the checkpoint in `file`, after checking that it is one of `command` with these
// `inputs` (name -> fingerprint or value): any difference is an InputError naming the input.
nlohmann::json load_checkpoint(const std::string& file, const std::string& command, const nlohmann::json& inputs);

}  // namespace apx::cli
