#include "core/data/object_features.hpp"

#include <filesystem>

#include "core/common/error.hpp"
#include "core/data/hdf5_reader.hpp"
#include "core/data/hdf5_writer.hpp"

namespace dt {
namespace {

constexpr const char* kSchema = "dextrack.object_features";

}  // namespace

std::string features_path(const FeaturesConfig& features, const ReferencesConfig& references) {
  if (!features.path.empty()) return features.path;
  std::filesystem::path p(references.path);
  return (p.parent_path() / (p.stem().string() + ".features.h5")).string();
}

void write_object_features(const std::string& path, const ObjectFeatures& f) {
  using namespace hdf5;
  write_atomically(path, [&](hid_t file) {
    write_attr(file, "schema", std::string(kSchema));
    write_attr(file, "version", 1.0);
    write_attr(file, "encoder", f.encoder);
    write_attr(file, "latent_dim", static_cast<double>(f.latent_dim));
    Handle all = create_group(file, "features");
    for (const auto& [id, v] : f.by_object)
      write_dataset(all.get(), id.c_str(), v, {v.size()}, {"the object encoder's latent of this object (the observation's object_feature)", "-"});
  });
}

ObjectFeatures read_object_features(const std::string& path) {
  using namespace hdf5;
  quiet();
  if (!std::filesystem::exists(path))
    throw InputError(path + ": no such object features file (run `dextrack features CONFIG`)");
  const Reader rd(path);
  Handle file = rd.open();
  const std::string schema = rd.attr_string(file.get(), "schema", "/");
  if (schema != kSchema) rd.fail("/", "schema is '" + schema + "', expected '" + kSchema + "'");
  ObjectFeatures f;
  f.encoder = rd.attr_string(file.get(), "encoder", "/");
  f.latent_dim = static_cast<std::size_t>(rd.attr_double(file.get(), "latent_dim", "/"));
  if (H5Lexists(file.get(), "features", H5P_DEFAULT) <= 0) rd.fail("/", "missing group 'features'");
  Handle all(H5Gopen2(file.get(), "features", H5P_DEFAULT), H5Gclose);
  for (const std::string& id : rd.children(all.get())) {
    hsize_t rows = 0;
    f.by_object[id] = rd.dataset(all.get(), id.c_str(), {}, rows, "features/" + id);
    if (rows != f.latent_dim)
      rd.fail("features/" + id, std::to_string(rows) + " values, latent_dim is " + std::to_string(f.latent_dim));
  }
  return f;
}

}  // namespace dt
