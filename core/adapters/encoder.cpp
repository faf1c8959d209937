#include "core/adapters/encoder.hpp"

namespace dt {

Encoder::Encoder(std::shared_ptr<const Plugin> plugin, std::size_t points, std::size_t latent, uint64_t seed,
                 const LearnerOptions& options)
    : instance_(std::move(plugin), DT_KIND_ENCODER), points_(points), latent_(latent) {
  const std::vector<dt_option> list = option_pairs(options);
  dt_encoder_spec spec{};
  spec.struct_size = sizeof(spec);
  spec.struct_version = DT_ENCODER_SPEC_VERSION;
  spec.points = static_cast<uint32_t>(points);
  spec.latent_dim = static_cast<uint32_t>(latent);
  spec.seed = seed;
  spec.option_count = static_cast<uint32_t>(list.size());
  spec.options = list.data();
  instance_.create(spec);
}

double Encoder::train(const std::vector<double>& clouds, std::size_t steps) {
  double loss = 0;
  instance_.call("train", &dt_encoder_vtable::train, clouds.data(), cloud_count(clouds), static_cast<uint32_t>(steps), &loss);
  return loss;
}

std::vector<double> Encoder::encode(const std::vector<double>& clouds) {
  std::vector<double> out(cloud_count(clouds) * latent_);
  instance_.call("encode", &dt_encoder_vtable::encode, clouds.data(), cloud_count(clouds), out.data());
  return out;
}

std::vector<double> Encoder::reconstruct(const std::vector<double>& clouds) {
  std::vector<double> out(clouds.size());
  instance_.call("reconstruct", &dt_encoder_vtable::reconstruct, clouds.data(), cloud_count(clouds), out.data());
  return out;
}

uint32_t Encoder::cloud_count(const std::vector<double>& clouds) const {
  return static_cast<uint32_t>(clouds.size() / (3 * points_));
}

}  // namespace dt
