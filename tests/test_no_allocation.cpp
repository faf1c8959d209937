// The environment's step loop allocates nothing: global operator new is counted while the
// environment steps (its own executable, so the counting replaces new for nothing else).
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "core/config/config.hpp"
#include "core/env/tracking_env.hpp"
#include "core/references/reference_generator.hpp"
#include "core/setup/experiment.hpp"
#include "test_support.hpp"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

TEST_CASE("the tracking environment's step allocates nothing", "[env][alloc]") {
  const dt::ExperimentConfig c = dt::parse_config(
      "experiment: alloc\n"
      "generate: {seed: 4, train: 0, s0: 2, s1: 0, s2: 0, s3: 0, instances_seen: 1, instances_novel: 1,"
      " frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}\n"
      "env: {worlds: 4, threads: 2}\n",
      "alloc.yaml");
  const dt::Experiment e = dt::prepare_experiment(c, dt::test::host());
  const dt::ReferenceSet refs = dt::generate_benchmark(e);
  dt::TrackingEnv env(e, refs);
  for (std::size_t w = 0; w < env.worlds(); ++w) env.reset(w, refs.sequences[w % refs.sequences.size()]);
  std::vector<double> actions(env.worlds() * env.dofs(), 0.1);
  env.step(actions.data());  // warm up (thread pool start-up)
  counting = true;
  for (int k = 0; k < 50; ++k) env.step(actions.data());
  counting = false;
  CHECK(allocations.load() == 0);
}
