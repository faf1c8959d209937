// Bullet: dextrack's adapter + C ABI against the plugin's engine loop called directly.
//   bench_bullet_step [config.yaml] [worlds] [trials]
#include "bullet_world.hpp"  // the plugin's engine code (its static library), for the raw loop

#include "bench/engine_bench.hpp"

namespace {

using namespace dt::bullet;

struct RawBullet {
  static dt_physics_model* model(const dt_scene* s) { return compile(*s).release(); }
  static dt_physics_world* create(dt_physics_model* m) {
    auto w = std::make_unique<dt_physics_world>();
    w->model = m;
    build(*w);
    return w.release();
  }
  static void destroy(dt_physics_world* w) { delete w; }
  static void reset(dt_physics_world* w, const double* q) { dt::bullet::reset(*w, q, nullptr); }
  static void step(dt_physics_world* w, const double* targets, unsigned substeps) {
    std::copy(targets, targets + w->targets.size(), w->targets.begin());
    const double h = w->model->dt / w->model->internal_steps;
    for (unsigned s = 0; s < substeps; ++s)
      for (int k = 0; k < w->model->internal_steps; ++k) {
        apply_controls(*w);
        w->world->stepSimulation(h, 0, h);
      }
    sync_transforms(*w);
  }
  static double object_z(dt_physics_world* w) {
    return body_frame(*w, static_cast<std::size_t>(w->model->object_body)).p.z();
  }
};

}  // namespace

int main(int argc, char** argv) { return run_engine_bench<RawBullet>("dextrack.physics.bullet", argc, argv); }
