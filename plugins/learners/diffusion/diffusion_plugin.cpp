// dextrack.generator.diffusion: DexTrack's homotopy generator, a conditional diffusion model over
// task representations, on libtorch (CPU).
#include <dextrack/dt_generator.h>
#include <dextrack/sdk.hpp>

#include <map>
#include <string>

#include "diffusion.hpp"

namespace {

using dt::sdk::Error;
using dt::sdk::guard;
using dt::sdk::require_ptr;

struct Handle {
  diffusion::Model model;
};

diffusion::Model& get(dt_generator* g) { return reinterpret_cast<Handle*>(require_ptr(g, "generator"))->model; }

dt_status create(const dt_generator_spec* spec_in, dt_generator** out) {
  return guard([&] {
    const dt_generator_spec spec = dt::sdk::read_struct(require_ptr(spec_in, "spec"));
    require_ptr(out, "out");
    std::map<std::string, std::string> text;
    for (uint32_t i = 0; i < spec.option_count; ++i) text[spec.options[i].key] = spec.options[i].value;
    dt::sdk::invalid_argument_as_status([&] {
      const diffusion::Options options = diffusion::parse_options(text);
      *out = reinterpret_cast<dt_generator*>(new Handle{diffusion::Model(spec.dim, spec.condition_dim, spec.seed, options)});
    });
  });
}

void destroy(dt_generator* g) {
  dt::sdk::guard_void([&] { delete reinterpret_cast<Handle*>(g); });
}

dt_status train(dt_generator* g, const double* examples, const double* conditions, uint32_t count, uint32_t steps,
                double* loss) {
  return guard([&] {
    dt::sdk::invalid_argument_as_status([&] {
      const double l = get(g).train(require_ptr(examples, "examples"), conditions, count, steps);
      if (loss) *loss = l;
    });
  });
}

dt_status sample(dt_generator* g, const double* conditions, uint32_t count, double* out) {
  return guard([&] { get(g).sample(conditions, count, require_ptr(out, "out")); });
}

dt_status save(dt_generator* g, dt_write_fn write, void* context) {
  return guard([&] {
    const std::string bytes = get(g).save();
    dt::sdk::write_state(write, context, bytes);
  });
}

dt_status load(dt_generator* g, const void* data, uint64_t size) {
  return guard([&] {
    dt::sdk::invalid_argument_as_status([&] { get(g).load(std::string(static_cast<const char*>(require_ptr(data, "data")), size)); });
  });
}

const dt_generator_vtable vtable = [] {
  dt_generator_vtable v{};
  v.struct_size = sizeof(v);
  v.struct_version = DT_GENERATOR_VTABLE_VERSION;
  v.last_error = dt::sdk::last_error;
  v.create = create;
  v.destroy = destroy;
  v.train = train;
  v.sample = sample;
  v.save = save;
  v.load = load;
  return v;
}();

const dt_plugin_descriptor descriptor = dt::sdk::descriptor(
    DT_KIND_GENERATOR, "dextrack.generator.diffusion", "1.0.0",
    "conditional diffusion model (DDPM, MLP denoiser) over task representations: homotopy parents, libtorch CPU", 0,
    &vtable);

}  // namespace

DT_DEFINE_PLUGIN(&descriptor)
