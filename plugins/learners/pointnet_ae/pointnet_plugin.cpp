// dextrack.encoder.pointnet_ae: DexTrack's object geometry feature, a PointNet autoencoder's
// latent, on libtorch (CPU).
#include <dextrack/dt_encoder.h>
#include <dextrack/sdk.hpp>

#include <map>
#include <string>

#include "pointnet.hpp"

namespace {

using dt::sdk::Error;
using dt::sdk::guard;
using dt::sdk::require_ptr;

struct Handle {
  pointnet::AutoEncoder encoder;
};

pointnet::AutoEncoder& get(dt_encoder* e) { return reinterpret_cast<Handle*>(require_ptr(e, "encoder"))->encoder; }

dt_status create(const dt_encoder_spec* spec_in, dt_encoder** out) {
  return guard([&] {
    const dt_encoder_spec spec = dt::sdk::read_struct(require_ptr(spec_in, "spec"));
    require_ptr(out, "out");
    if (spec.points == 0 || spec.latent_dim == 0) throw Error(DT_ERROR_INVALID_ARGUMENT, "points and latent_dim must be positive");
    std::map<std::string, std::string> text;
    for (uint32_t i = 0; i < spec.option_count; ++i) text[spec.options[i].key] = spec.options[i].value;
    pointnet::Options options;
    dt::sdk::invalid_argument_as_status([&] { options = pointnet::parse_options(text); });
    *out = reinterpret_cast<dt_encoder*>(new Handle{pointnet::AutoEncoder(spec.points, spec.latent_dim, spec.seed, options)});
  });
}

void destroy(dt_encoder* e) {
  dt::sdk::guard_void([&] { delete reinterpret_cast<Handle*>(e); });
}

dt_status train(dt_encoder* e, const double* clouds, uint32_t count, uint32_t steps, double* loss) {
  return guard([&] {
    const double l = get(e).train(require_ptr(clouds, "clouds"), count, steps);
    if (loss) *loss = l;
  });
}

dt_status encode(dt_encoder* e, const double* clouds, uint32_t count, double* latents) {
  return guard([&] { get(e).encode(require_ptr(clouds, "clouds"), count, require_ptr(latents, "latents")); });
}

dt_status reconstruct(dt_encoder* e, const double* clouds, uint32_t count, double* out) {
  return guard([&] { get(e).reconstruct(require_ptr(clouds, "clouds"), count, require_ptr(out, "out")); });
}

dt_status save(dt_encoder* e, dt_write_fn write, void* context) {
  return guard([&] {
    const std::string bytes = get(e).save();
    dt::sdk::write_state(write, context, bytes);
  });
}

dt_status load(dt_encoder* e, const void* data, uint64_t size) {
  return guard([&] {
    dt::sdk::invalid_argument_as_status([&] { get(e).load(std::string(static_cast<const char*>(require_ptr(data, "data")), size)); });
  });
}

const dt_encoder_vtable vtable = [] {
  dt_encoder_vtable v{};
  v.struct_size = sizeof(v);
  v.struct_version = DT_ENCODER_VTABLE_VERSION;
  v.last_error = dt::sdk::last_error;
  v.create = create;
  v.destroy = destroy;
  v.train = train;
  v.encode = encode;
  v.reconstruct = reconstruct;
  v.save = save;
  v.load = load;
  return v;
}();

const dt_plugin_descriptor descriptor = dt::sdk::descriptor(
    DT_KIND_ENCODER, "dextrack.encoder.pointnet_ae", "1.0.0",
    "PointNet autoencoder (Chamfer loss): object geometry features, libtorch CPU", 0, &vtable);

}  // namespace

DT_DEFINE_PLUGIN(&descriptor)
