// Checkpoint files: the host's envelope around a plugin's own bytes (a learner's, an encoder's, a
// generator's):
//   "DEXTRACK-CHECKPOINT 1\n", u64 length + JSON metadata (plugin, dimensions, options, the
//   training loop's state), u64 length + the plugin's bytes, u64 FNV-1a hash of all that precedes.
// It is written atomically; a truncated or altered file is refused before the plugin sees it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace dt {

void write_checkpoint_bytes(const std::string& path, const nlohmann::json& meta, const std::string& state);
// Verifies the envelope; returns the metadata and fills `learner_bytes`. Throws InputError naming
// the file and what is wrong with it.
nlohmann::json read_checkpoint(const std::string& path, std::string* learner_bytes = nullptr);

}  // namespace dt
