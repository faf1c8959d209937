#include "core/data/hdf5_writer.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "core/common/atomic_file.hpp"
#include "core/common/error.hpp"

namespace dt::hdf5 {

void write_atomically(const std::string& path, const std::function<void(hid_t file)>& fill) {
  quiet();
  const std::filesystem::path target(path);
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path());
  const std::string temp = atomic_temporary(path);
  try {
    Handle file(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) throw Error(path + ": cannot create the file");
    fill(file.get());
  } catch (...) {
    std::remove(temp.c_str());
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(temp, target, ec);
  if (ec) {
    std::remove(temp.c_str());
    throw Error(path + ": cannot rename the temporary file into place: " + ec.message());
  }
}

}  // namespace dt::hdf5
