#include "core/adapters/encoder.hpp"

#include <cstring>

#include "core/adapters/host_callbacks.hpp"
#include "core/adapters/plugin_vtable.hpp"
#include "core/common/error.hpp"

namespace dt {
Encoder::Encoder(std::shared_ptr<const Plugin> plugin, std::size_t points, std::size_t latent, uint64_t seed,
                 const LearnerOptions& options)
    : plugin_(std::move(plugin)), points_(points), latent_(latent) {
  vt_ = plugin_vtable<dt_encoder_vtable>(plugin_.get(), DT_KIND_ENCODER);
  std::vector<dt_option> list;
  for (const auto& [k, v] : options) list.push_back({k.c_str(), v.c_str()});
  dt_encoder_spec spec{};
  spec.struct_size = sizeof(spec);
  spec.struct_version = DT_ENCODER_SPEC_VERSION;
  spec.points = static_cast<uint32_t>(points);
  spec.latent_dim = static_cast<uint32_t>(latent);
  spec.seed = seed;
  spec.option_count = static_cast<uint32_t>(list.size());
  spec.options = list.data();
  check(vt_.create(&spec, &handle_), "create");
}

Encoder::~Encoder() {
  if (handle_) vt_.destroy(handle_);
}

double Encoder::train(const std::vector<double>& clouds, std::size_t steps) {
  double loss = 0;
  check(vt_.train(handle_, clouds.data(), static_cast<uint32_t>(clouds.size() / (3 * points_)), static_cast<uint32_t>(steps), &loss),
        "train");
  return loss;
}

std::vector<double> Encoder::encode(const std::vector<double>& clouds) {
  const std::size_t count = clouds.size() / (3 * points_);
  std::vector<double> out(count * latent_);
  check(vt_.encode(handle_, clouds.data(), static_cast<uint32_t>(count), out.data()), "encode");
  return out;
}

std::vector<double> Encoder::reconstruct(const std::vector<double>& clouds) {
  std::vector<double> out(clouds.size());
  check(vt_.reconstruct(handle_, clouds.data(), static_cast<uint32_t>(clouds.size() / (3 * points_)), out.data()),
        "reconstruct");
  return out;
}

std::string Encoder::save() const {
  std::string bytes;
  check(vt_.save(handle_, string_writer(*plugin_), &bytes), "save");
  return bytes;
}

void Encoder::load(const std::string& bytes) { check(vt_.load(handle_, bytes.data(), bytes.size()), "load"); }

}  // namespace dt
