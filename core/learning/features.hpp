// The `features` stage: train the encoder on point clouds of every object of the references and
// cache each object's latent in the object features file (object_features.hpp).
#pragma once

#include <string>

#include "core/data/reference.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

// Mean symmetric Chamfer distance (mean squared nearest-neighbour distance both ways), m^2.
double chamfer_distance(const double* a, const double* b, std::size_t points);

struct FeaturesReport {
  std::size_t objects = 0;
  double loss = 0;             // reconstruction Chamfer of the final clouds, mean over objects
  double between_objects = 0;  // mean Chamfer between each object's cloud and every other's
  double wall_s = 0;
  std::string path;
};

// Trains the encoder on every object of `references` and writes the features file and the
// encoder's checkpoint (<path>.encoder.ckpt).
FeaturesReport compute_features(const Experiment& experiment, const ReferenceSet& references);

// Encodes every object of `references` with an already trained encoder (`checkpoint`, an
// <features>.encoder.ckpt of compute_features), without training, and writes the features file:
// new objects for a trained generalist. `loss` is the reconstruction Chamfer on these objects.
// The checkpoint's encoder plugin must be the experiment's; its dimensions replace the config's.
FeaturesReport encode_features(const Experiment& experiment, const ReferenceSet& references, const std::string& checkpoint);

}  // namespace dt
