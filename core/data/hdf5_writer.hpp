// Writing HDF5 with the C API: RAII handles, attributes, datasets, and atomic files. Internal to
// core (references and demonstrations share it); readers stay with their formats.
#pragma once

#include <hdf5.h>

#include <algorithm>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "core/common/error.hpp"

namespace dt::hdf5 {

// --- a thin RAII layer over the HDF5 C API -----------------------------------------------------
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

inline void quiet() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become our exceptions, not stderr spam
    return true;
  }();
  (void)done;
}

inline Handle string_type(std::size_t length) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), std::max<std::size_t>(1, length));
  H5Tset_strpad(t.get(), H5T_STR_NULLTERM);
  return t;
}

inline void write_attr(hid_t loc, const char* name, const std::string& value) {
  Handle type = string_type(value.size() + 1);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Awrite(attr.get(), type.get(), value.c_str()) < 0)
    throw Error(std::string("HDF5: cannot write attribute ") + name);
}

inline void write_attr(hid_t loc, const char* name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(loc, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value) < 0)
    throw Error(std::string("HDF5: cannot write attribute ") + name);
}

// Strings as one buffer of fixed-width, NUL-padded cells (HDF5's fixed-length string arrays);
// `width` gets the cell size.
inline std::vector<char> fixed_width(const std::vector<std::string>& values, std::size_t& width) {
  width = 1;
  for (const auto& v : values) width = std::max(width, v.size() + 1);
  std::vector<char> buffer(width * values.size(), '\0');
  for (std::size_t i = 0; i < values.size(); ++i)
    std::copy(values[i].begin(), values[i].end(), buffer.begin() + static_cast<long>(i * width));
  return buffer;
}

inline void write_attr(hid_t loc, const char* name, const std::vector<std::string>& values) {
  std::size_t width = 1;
  const std::vector<char> buffer = fixed_width(values, width);
  Handle type = string_type(width);
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle attr(H5Acreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Awrite(attr.get(), type.get(), buffer.data()) < 0)
    throw Error(std::string("HDF5: cannot write attribute ") + name);
}

// No modification times in the file: the same references give a byte-identical file.
inline Handle untimed(hid_t property_class) {
  Handle p(H5Pcreate(property_class), H5Pclose);
  H5Pset_obj_track_times(p.get(), false);
  return p;
}

// What a dataset holds, written as its `description` and `units` attributes: every dataset
// dextrack writes says both, so a file explains itself to h5py or HDFView.
struct Meaning {
  std::string description, units;
};

template <class T>
inline void write_dataset(hid_t loc, const char* name, const std::vector<T>& data, const std::vector<hsize_t>& dims,
                          const Meaning& meaning) {
  const hid_t file_type = std::is_same<T, double>::value ? H5T_IEEE_F64LE : H5T_STD_I32LE;
  const hid_t mem_type = std::is_same<T, double>::value ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT32;
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle dcpl = untimed(H5P_DATASET_CREATE);
  // Fletcher32 on every non-empty dataset (a filter needs a chunked layout: one chunk, the whole
  // dataset): the reader refuses a damaged dataset instead of returning altered values.
  if (!dims.empty() && std::all_of(dims.begin(), dims.end(), [](hsize_t d) { return d > 0; }) &&
      (H5Pset_chunk(dcpl.get(), static_cast<int>(dims.size()), dims.data()) < 0 || H5Pset_fletcher32(dcpl.get()) < 0))
    throw Error(std::string("HDF5: cannot set the checksum of dataset ") + name);
  Handle set(H5Dcreate2(loc, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
  if (!set.ok() || H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw Error(std::string("HDF5: cannot write dataset ") + name);
  write_attr(set.get(), "description", meaning.description);
  write_attr(set.get(), "units", meaning.units);
}

// A 1-d dataset of fixed-length strings (h5py reads bytes, as robomimic's masks are).
inline void write_strings(hid_t loc, const char* name, const std::vector<std::string>& values, const Meaning& meaning) {
  std::size_t width = 1;
  const std::vector<char> buffer = fixed_width(values, width);
  Handle type = string_type(width);
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle dcpl = untimed(H5P_DATASET_CREATE);
  Handle set(H5Dcreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
  if (!set.ok() || (n > 0 && H5Dwrite(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()) < 0))
    throw Error(std::string("HDF5: cannot write dataset ") + name);
  write_attr(set.get(), "description", meaning.description);
  write_attr(set.get(), "units", meaning.units);
}

inline void write_attr_int(hid_t loc, const char* name, long long value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(loc, name, H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Awrite(attr.get(), H5T_NATIVE_LLONG, &value) < 0)
    throw Error(std::string("HDF5: cannot write attribute ") + name);
}

inline Handle create_group(hid_t loc, const std::string& name) {
  Handle gcpl = untimed(H5P_GROUP_CREATE);
  Handle g(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
  if (!g.ok()) throw Error("HDF5: cannot create group " + name);
  return g;
}

// Writes through `fill` into <path>.tmp.<pid>, then renames it into place; a failure leaves the
// previous file untouched and no temporary behind.
void write_atomically(const std::string& path, const std::function<void(hid_t file)>& fill);

}  // namespace dt::hdf5
