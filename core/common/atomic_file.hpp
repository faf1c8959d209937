// Writes that never leave a half-written file: write a sibling temporary, flush, rename.
#pragma once

#include <string>

namespace dt {

void write_file_atomic(const std::string& path, const std::string& content);

// The temporary an atomic write of `path` goes through, <path>.tmp.<pid>. Removes the ones of the
// same target that a killed writer left behind (their process is gone), so a kill -9 leaves no
// litter past the next write of that file.
std::string atomic_temporary(const std::string& path);

// Whether the process a temporary's name ends with (<pid>) is gone: its writer was killed, and
// what it left can be removed. False for this process and for anything that is not a pid.
bool writer_is_gone(const std::string& pid);

}  // namespace dt
