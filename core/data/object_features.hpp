// The object features file the environment reads (HDF5 dextrack.object_features v1:
// /features/<object id>, one latent per object), written by the `features` stage.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/config/config.hpp"

namespace dt {

struct ObjectFeatures {
  std::string encoder;
  std::size_t latent_dim = 0;
  std::map<std::string, std::vector<double>> by_object;
};

// features.path, or <references.path without .h5>.features.h5 when empty.
std::string features_path(const FeaturesConfig& features, const ReferencesConfig& references);
void write_object_features(const std::string& path, const ObjectFeatures& features);  // atomic
ObjectFeatures read_object_features(const std::string& path);                          // InputError naming the file

}  // namespace dt
