// Writes that never leave a half-written file: write a sibling temporary, flush, rename.
#pragma once

#include <string>

namespace dt {

void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace dt
