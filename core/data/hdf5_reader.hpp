// Reading HDF5 with the C API, every failure naming the file, the place and what was expected.
// Internal to core (references and demonstrations share it).
#pragma once

#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/data/hdf5_writer.hpp"

namespace dt::hdf5 {

// --- reading, with every failure naming where it happened ---------------------------------------
class Reader {
 public:
  static constexpr const char* kRewrite =
      "this reader takes HDF5 1.10's format, with metadata checksums; write it again with this version "
      "of dextrack, or rewrite it: `h5repack -L IN OUT` (Debian's hdf5-tools), or h5py with "
      "libver=('v110', 'v110')";
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(file_ + ": " + where + ": " + what);
  }

  // Every attribute read starts here. The object's header must be one the library checksums
  // (version 2): version 1 headers are decoded unchecked, and libhdf5 1.10 reads past a damaged
  // attribute message's end (found by fuzz_references).
  bool has_attr(hid_t loc, const char* name) const {
    H5O_info_t info;
    if (H5Oget_info2(loc, &info, H5O_INFO_HDR) < 0) fail("object header", "unreadable (a damaged file?)");
    if (info.hdr.version < 2)
      fail("object header", "version " + std::to_string(info.hdr.version) + " (no checksum): " + kRewrite);
    return H5Aexists(loc, name) > 0;
  }

  // Opens `file_` read-only; refuses HDF5's oldest format (superblock 0 or 1: no checksums).
  Handle open() const {
    Handle file(H5Fopen(file_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) throw InputError(file_ + ": not an HDF5 file");
    H5F_info2_t info;
    if (H5Fget_info2(file.get(), &info) < 0) fail("/", "unreadable superblock");
    if (info.super.version < 2)
      fail("/", "written in HDF5's oldest format (superblock version " + std::to_string(info.super.version) +
                    ", no checksums): " + kRewrite);
    return file;
  }

  std::string attr_string(hid_t loc, const char* name, const std::string& where) const {
    if (!has_attr(loc, name)) fail(where, std::string("missing attribute '") + name + "'");
    Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
    Handle type(H5Aget_type(attr.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING) fail(where, std::string("attribute '") + name + "' is not a string");
    if (H5Tis_variable_str(type.get()) > 0) {
      char* value = nullptr;
      Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.get(), H5T_VARIABLE);
      if (H5Aread(attr.get(), mem.get(), &value) < 0) fail(where, std::string("cannot read '") + name + "'");
      std::string out = value ? value : "";
      H5free_memory(value);
      return out;
    }
    std::vector<char> buffer(H5Tget_size(type.get()) + 1, '\0');
    if (H5Aread(attr.get(), type.get(), buffer.data()) < 0) fail(where, std::string("cannot read '") + name + "'");
    return std::string(buffer.data());
  }

  double attr_double(hid_t loc, const char* name, const std::string& where) const {
    if (!has_attr(loc, name)) fail(where, std::string("missing attribute '") + name + "'");
    Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
    double v = 0;
    if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) < 0) fail(where, std::string("attribute '") + name + "' is not a number");
    if (!std::isfinite(v)) fail(where, std::string("attribute '") + name + "' is " + std::to_string(v) + ", not a finite number");
    return v;
  }

  std::vector<std::string> attr_strings(hid_t loc, const char* name, const std::string& where) const {
    if (!has_attr(loc, name)) fail(where, std::string("missing attribute '") + name + "'");
    Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
    Handle type(H5Aget_type(attr.get()), H5Tclose);
    Handle space(H5Aget_space(attr.get()), H5Sclose);
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
      fail(where, std::string("attribute '") + name + "' must be an array of fixed-length strings");
    const std::size_t width = H5Tget_size(type.get());
    std::vector<char> buffer(width * static_cast<std::size_t>(n) + 1, '\0');
    if (H5Aread(attr.get(), type.get(), buffer.data()) < 0) fail(where, std::string("cannot read '") + name + "'");
    std::vector<std::string> out;
    for (hssize_t i = 0; i < n; ++i) {
      const char* s = buffer.data() + static_cast<std::size_t>(i) * width;
      out.emplace_back(s, strnlen(s, width));
    }
    return out;
  }

  // A dataset of doubles (or ints, converted) whose trailing dimensions must equal `tail`.
  std::vector<double> dataset(hid_t loc, const char* name, const std::vector<hsize_t>& tail, hsize_t& rows,
                              const std::string& where, bool required = true) const {
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) {
      if (required) fail(where, std::string("missing dataset '") + name + "'");
      rows = 0;
      return {};
    }
    Handle set(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
    Handle space(H5Dget_space(set.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    std::ostringstream want;
    want << "(T";
    for (hsize_t d : tail) want << ", " << d;
    want << ")";
    bool shape_ok = dims.size() == tail.size() + 1;
    for (std::size_t i = 0; shape_ok && i < tail.size(); ++i) shape_ok = dims[i + 1] == tail[i];
    if (!shape_ok) {
      std::ostringstream got;
      got << "(";
      for (std::size_t i = 0; i < dims.size(); ++i) got << (i ? ", " : "") << dims[i];
      got << ")";
      fail(where, std::string(name) + ": expected shape " + want.str() + ", got " + got.str());
    }
    rows = dims[0];
    std::size_t n = 1;
    for (hsize_t d : dims) n *= d;
    // Allocation is bounded by what the file stores: a header claiming 10^9 frames is refused
    // before anything is allocated.
    Handle type(H5Dget_type(set.get()), H5Tclose);
    const hsize_t stored = H5Dget_storage_size(set.get());
    if (n > 0 && stored / std::max<std::size_t>(1, H5Tget_size(type.get())) < n)
      fail(where, std::string(name) + ": claims " + std::to_string(n) + " values but the file stores " +
                      std::to_string(stored) + " bytes for it (truncated or damaged)");
    std::vector<double> out(n);
    if (n > 0 && H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
      Handle dcpl(H5Dget_create_plist(set.get()), H5Pclose);
      unsigned flags = 0;
      std::size_t count = 0;
      const bool checksummed = H5Pget_filter_by_id2(dcpl.get(), H5Z_FILTER_FLETCHER32, &flags, &count, nullptr, 0,
                                                    nullptr, nullptr) >= 0;
      fail(where, std::string(name) + (checksummed ? ": its checksum (Fletcher32) does not match: the file is damaged"
                                                   : ": not numeric"));
    }
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(out[i]))
        fail(where, std::string(name) + ": value " + std::to_string(out[i]) + " at row " +
                        std::to_string(i / std::max<std::size_t>(1, n / std::max<hsize_t>(1, rows))) +
                        " is not finite");
    return out;
  }

  std::vector<std::string> children(hid_t group) const {
    std::vector<std::string> names;
    H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, nullptr,
               [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
                 static_cast<std::vector<std::string>*>(data)->emplace_back(name);
                 return 0;
               },
               &names);
    return names;
  }

 private:
  std::string file_;
};

}  // namespace dt::hdf5
