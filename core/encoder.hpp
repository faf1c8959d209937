// Object geometry features: the adapter over an encoder plugin, the `features` stage (train the
// encoder on point clouds of every object of the references, cache each object's latent) and the
// features file the environment reads (HDF5 dextrack.object_features v1: /features/<object id>).
#pragma once

#include <dextrack/dt_encoder.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/experiment.hpp"
#include "core/learner.hpp"
#include "core/reference.hpp"

namespace dt {

class Encoder {
 public:
  Encoder(std::shared_ptr<const Plugin> plugin, std::size_t points, std::size_t latent, uint64_t seed,
          const LearnerOptions& options);
  ~Encoder();
  Encoder(const Encoder&) = delete;
  Encoder& operator=(const Encoder&) = delete;

  std::size_t points() const { return points_; }
  std::size_t latent_dim() const { return latent_; }
  double train(const std::vector<double>& clouds, std::size_t steps);  // returns the last loss
  std::vector<double> encode(const std::vector<double>& clouds);
  std::vector<double> reconstruct(const std::vector<double>& clouds);
  std::string save() const;
  void load(const std::string& bytes);

 private:
  void check(int32_t status, const char* what) const { check_status(status, *plugin_, what, vt_.last_error); }
  std::shared_ptr<const Plugin> plugin_;
  dt_encoder_vtable vt_{};
  dt_encoder* handle_ = nullptr;
  std::size_t points_, latent_;
};

struct ObjectFeatures {
  std::string encoder;
  std::size_t latent_dim = 0;
  std::map<std::string, std::vector<double>> by_object;
};

// features.path, or <references.path without .h5>.features.h5 when empty.
std::string features_path(const ExperimentConfig& config);
void write_object_features(const std::string& path, const ObjectFeatures& features);  // atomic
ObjectFeatures read_object_features(const std::string& path);                          // InputError naming the file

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

}  // namespace dt
