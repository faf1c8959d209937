// dextrack.learner.ppo_il: PPO with DexTrack's action supervision, on libtorch (CPU).
#include <dextrack/dt_learner.h>
#include <dextrack/sdk.hpp>

#include <map>
#include <stdexcept>
#include <string>

#include "ppo.hpp"

namespace {

using dt::sdk::Error;
using dt::sdk::guard;
using dt::sdk::require_ptr;

struct Handle {
  ppo::Learner learner;
  std::size_t obs_dim, act_dim;
};

dt_status create(const dt_learner_spec* spec_in, dt_learner** out) {
  return guard([&] {
    const dt_learner_spec spec = dt::sdk::read_struct(require_ptr(spec_in, "spec"));
    require_ptr(out, "out");
    if (spec.observation_dim == 0 || spec.action_dim == 0)
      throw Error(DT_ERROR_INVALID_ARGUMENT, "observation_dim and action_dim must be positive");
    std::map<std::string, std::string> text;
    for (uint32_t i = 0; i < spec.option_count; ++i) {
      const dt_option& o = spec.options[i];
      if (o.key == nullptr || o.value == nullptr) throw Error(DT_ERROR_INVALID_ARGUMENT, "option with a null key or value");
      text[o.key] = o.value;
    }
    ppo::Group group;
    if (spec.collective != nullptr) {  // zero in a version-1 spec
      const dt_collective c = dt::sdk::read_struct(spec.collective);
      if (c.ranks < 1 || c.rank >= c.ranks || c.sum == nullptr)
        throw Error(DT_ERROR_INVALID_ARGUMENT, "collective: rank " + std::to_string(c.rank) + " of " +
                                                   std::to_string(c.ranks) + (c.sum ? "" : ", no sum"));
      group.rank = c.rank;
      group.ranks = c.ranks;
      group.sum = [c](double* values, std::size_t count) {
        if (!dt::sdk::callback_ok(c.sum(c.context, values, count)))
          throw std::runtime_error("the host's collective sum failed");
      };
    }
    try {
      const ppo::Options options = ppo::parse_options(text);
      *out = reinterpret_cast<dt_learner*>(new Handle{
          ppo::Learner(spec.observation_dim, spec.action_dim, spec.seed, options, group), spec.observation_dim, spec.action_dim});
    } catch (const std::invalid_argument& e) {
      throw Error(DT_ERROR_INVALID_ARGUMENT, e.what());
    }
  });
}

void destroy(dt_learner* l) {
  dt::sdk::guard_void([&] { delete reinterpret_cast<Handle*>(l); });
}

Handle& handle(dt_learner* l) { return *reinterpret_cast<Handle*>(require_ptr(l, "learner")); }

dt_status act(dt_learner* l, const double* observations, uint32_t count, int32_t deterministic, double* actions,
              double* means, double* log_probs, double* values) {
  return guard([&] {
    Handle& h = handle(l);
    require_ptr(observations, "observations");
    require_ptr(actions, "actions");
    if (count == 0) return;
    h.learner.act(observations, count, deterministic != 0, actions, means, log_probs, values);
  });
}

dt_status update(dt_learner* l, const dt_learner_batch* batch_in, dt_learner_stats* stats) {
  return guard([&] {
    Handle& h = handle(l);
    const dt_learner_batch in = dt::sdk::read_struct(require_ptr(batch_in, "batch"));
    ppo::Batch b;
    b.steps = in.steps;
    b.envs = in.envs;
    b.observations = require_ptr(in.observations, "batch.observations");
    b.actions = require_ptr(in.actions, "batch.actions");
    b.log_probs = require_ptr(in.log_probs, "batch.log_probs");
    b.values = require_ptr(in.values, "batch.values");
    b.rewards = require_ptr(in.rewards, "batch.rewards");
    b.dones = require_ptr(in.dones, "batch.dones");
    b.last_values = require_ptr(in.last_values, "batch.last_values");
    b.expert_actions = in.expert_actions;
    b.expert_mask = in.expert_mask;
    ppo::Stats s;
    try {
      s = h.learner.update(b);
    } catch (const std::invalid_argument& e) {
      throw Error(DT_ERROR_INVALID_ARGUMENT, e.what());
    }
    if (stats != nullptr) {
      dt_learner_stats out = dt::sdk::init_struct<dt_learner_stats>(DT_LEARNER_STATS_VERSION);
      out.policy_loss = s.policy_loss;
      out.value_loss = s.value_loss;
      out.imitation_loss = s.imitation_loss;
      out.entropy = s.entropy;
      out.kl = s.kl;
      out.learning_rate = s.learning_rate;
      out.clip_fraction = s.clip_fraction;
      out.sigma = s.sigma;
      const uint32_t size = stats->struct_size < sizeof(out) ? stats->struct_size : static_cast<uint32_t>(sizeof(out));
      out.struct_size = size;
      std::memcpy(stats, &out, size);
    }
  });
}

dt_status save(dt_learner* l, dt_write_fn write, void* context) {
  return guard([&] {
    Handle& h = handle(l);
    if (write == nullptr) throw Error(DT_ERROR_INVALID_ARGUMENT, "write is null");
    const std::string bytes = h.learner.save();
    dt::sdk::write_state(write, context, bytes);
  });
}

dt_status load(dt_learner* l, const void* data, uint64_t size) {
  return guard([&] {
    Handle& h = handle(l);
    require_ptr(data, "data");
    dt::sdk::invalid_argument_as_status([&] { h.learner.load(std::string(static_cast<const char*>(data), size)); });
  });
}

dt_status export_policy(dt_learner* l, const char* format, dt_write_fn write, void* context) {
  return guard([&] {
    Handle& h = handle(l);
    if (write == nullptr) throw Error(DT_ERROR_INVALID_ARGUMENT, "write is null");
    const std::string f = require_ptr(format, "format");
    if (f != "torchscript") throw Error(DT_ERROR_UNSUPPORTED, "format '" + f + "': ppo_il exports torchscript");
    dt::sdk::write_state(write, context, h.learner.export_torchscript());
  });
}

const dt_learner_vtable vtable = [] {
  dt_learner_vtable v{};
  v.struct_size = sizeof(v);
  v.struct_version = DT_LEARNER_VTABLE_VERSION;
  v.last_error = dt::sdk::last_error;
  v.create = create;
  v.destroy = destroy;
  v.act = act;
  v.update = update;
  v.save = save;
  v.load = load;
  v.export_policy = export_policy;
  return v;
}();

const dt_plugin_descriptor descriptor = dt::sdk::descriptor(
    DT_KIND_LEARNER, "dextrack.learner.ppo_il", "1.3.0",
    "PPO + action supervision (DexTrack eq. 4), Gaussian MLP policy, libtorch CPU",
    DT_LEARNER_CAP_EXPORT | DT_LEARNER_CAP_COLLECTIVE, &vtable);

}  // namespace

DT_DEFINE_PLUGIN(&descriptor)
