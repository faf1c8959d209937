// ODE: dextrack's adapter + C ABI against the plugin's engine loop called directly.
//   bench_ode_step [config.yaml] [worlds] [trials]
#include "ode_world.hpp"  // the plugin's engine code (its static library), for the raw loop

#include "bench/engine_bench.hpp"

namespace {

using namespace dt::ode;

struct RawOde {
  static dt_physics_model* model(const dt_scene* s) {
    dInitODE2(0);
    return compile(*s).release();
  }
  static dt_physics_world* create(dt_physics_model* m) {
    ensure_thread();
    auto w = std::make_unique<dt_physics_world>();
    w->model = m;
    build(*w);
    return w.release();
  }
  static void destroy(dt_physics_world* w) {
    dt::ode::destroy(*w);
    delete w;
  }
  static void reset(dt_physics_world* w, const double* q) {
    place(*w, q, nullptr);
    w->targets.assign(q, q + w->model->dof_body.size());
    w->time = 0;
  }
  static void step(dt_physics_world* w, const double* targets, unsigned substeps) {
    ensure_thread();
    std::copy(targets, targets + w->targets.size(), w->targets.begin());
    for (unsigned s = 0; s < substeps; ++s) {
      apply_pd(*w);
      w->contact_count = 0;
      dSpaceCollide(w->space, w, near_callback);
      dWorldStep(w->world, w->model->dt);
      dJointGroupEmpty(w->contact_group);
    }
  }
  static double object_z(dt_physics_world* w) {
    return body_frame(*w, static_cast<std::size_t>(w->model->object_body)).p.z();
  }
};

}  // namespace

int main(int argc, char** argv) { return run_engine_bench<RawOde>("dextrack.physics.ode", argc, argv); }
