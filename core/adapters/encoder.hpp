// The C++ adapter over an encoder plugin (object geometry features): features.hpp trains it,
// object_features.hpp is the file of its latents.
#pragma once

#include <dextrack/dt_encoder.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/adapters/learner.hpp"
#include "core/adapters/plugin_instance.hpp"

namespace dt {

class Encoder {
 public:
  Encoder(std::shared_ptr<const Plugin> plugin, std::size_t points, std::size_t latent, uint64_t seed,
          const LearnerOptions& options);

  std::size_t points() const { return points_; }
  std::size_t latent_dim() const { return latent_; }
  double train(const std::vector<double>& clouds, std::size_t steps);  // returns the last loss
  std::vector<double> encode(const std::vector<double>& clouds);
  std::vector<double> reconstruct(const std::vector<double>& clouds);
  std::string save() const { return instance_.save(); }
  void load(const std::string& bytes) { instance_.load(bytes); }

 private:
  uint32_t cloud_count(const std::vector<double>& clouds) const;

  PluginInstance<dt_encoder_vtable, dt_encoder> instance_;
  std::size_t points_, latent_;
};

}  // namespace dt
