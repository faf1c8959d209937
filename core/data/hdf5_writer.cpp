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
    // HDF5 1.10's format: the superblock, every object header and chunk index carry checksums the
    // library checks on read, so a damaged header is refused before anything decodes it.
    Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (H5Pset_libver_bounds(access.get(), H5F_LIBVER_V110, H5F_LIBVER_V110) < 0) throw Error(path + ": cannot set the file format");
    Handle create = untimed(H5P_FILE_CREATE);  // the root group's header too: the same data, the same bytes
    Handle file(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, create.get(), access.get()), H5Fclose);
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
