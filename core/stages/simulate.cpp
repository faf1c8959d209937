#include "core/stages/simulate.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <chrono>
#include <filesystem>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>

#include "core/adapters/physics.hpp"
#include "core/common/progress.hpp"
#include "core/scene/kinematics.hpp"
#include "core/stages/target_script.hpp"

namespace dt {

SimulateSummary run_simulate(const Experiment& e) {
  const SimulateConfig& cfg = e.config.simulate;
  const Scene& scene = e.scene;
  auto model = PhysicsModel::compile(e.physics, scene);
  if (!cfg.export_native.empty())
    model->export_native((std::filesystem::path(e.config.run_dir) / cfg.export_native).string());
  std::vector<std::unique_ptr<World>> worlds;
  for (unsigned i = 0; i < cfg.worlds; ++i) worlds.push_back(model->create_world());

  SimulateSummary s;
  s.physics = e.physics->name;
  s.hand = e.hand_plugin->name;
  s.worlds = cfg.worlds;
  s.threads = cfg.threads;
  const double control_dt = scene.timestep_s * scene.substeps;
  s.control_steps = std::lround(cfg.duration_s / control_dt);

  WorldState state(scene.dof_count(), scene.bodies.size());
  worlds[0]->read(state);
  s.object_start_z = s.object_max_z = state.object_pose[2];

  const TargetScript script(cfg, scene);
  std::vector<double> targets(scene.dof_count());
  tbb::task_arena arena(static_cast<int>(cfg.threads));
  Progress progress("simulate", s.control_steps, "control steps");
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; k < s.control_steps; ++k) {
    script.targets(static_cast<double>(k) * control_dt, targets.data());
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, worlds.size(), [&](std::size_t w) {
        worlds[w]->set_targets(targets.data(), targets.size());
        worlds[w]->step(scene.substeps);
      });
    });
    worlds[0]->read(state, false);
    s.object_max_z = std::max(s.object_max_z, state.object_pose[2]);
    progress.update(k + 1);
  }
  s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.finish();

  worlds[0]->read(state);
  s.simulated_s = state.time_s;
  s.object_end_z = state.object_pose[2];
  s.final_contacts = state.contact_count;
  for (std::size_t d = 0; d < targets.size(); ++d)
    s.max_target_error = std::max(s.max_target_error, std::abs(targets[d] - state.hand_qpos[d]));
  s.physics_steps_per_s =
      s.wall_s > 0 ? static_cast<double>(s.control_steps) * scene.substeps * cfg.worlds / s.wall_s : 0.0;
  const std::vector<Pose> poses = poses_from_buffer(state.body_poses);
  for (const LinkPoint& tip : e.hand.fingertips) {
    const Eigen::Vector3d p = link_point(scene, poses, tip.link, tip.offset);
    s.fingertip_names.push_back(tip.name);
    s.fingertips.push_back({p.x(), p.y(), p.z()});
  }
  return s;
}

void print_summary(const SimulateSummary& s, std::ostream& out) {
  out << std::fixed << std::setprecision(3);
  out << "physics " << s.physics << ", hand " << s.hand << ", " << s.worlds << " world(s) on " << s.threads
      << " thread(s)\n";
  out << "  simulated            " << s.simulated_s << " s in " << s.control_steps << " control steps ("
      << std::setprecision(2) << s.wall_s << " s wall, " << std::setprecision(0) << s.physics_steps_per_s
      << " physics steps/s)\n"
      << std::setprecision(3);
  out << "  object height        start " << s.object_start_z << " m, max " << s.object_max_z << " m, end "
      << s.object_end_z << " m (rose " << std::setprecision(1) << 100.0 * (s.object_end_z - s.object_start_z)
      << " cm)\n"
      << std::setprecision(3);
  out << "  hand-object contacts " << s.final_contacts << " at the end\n";
  out << "  max |target - q|     " << s.max_target_error << " at the end\n";
  for (std::size_t i = 0; i < s.fingertips.size(); ++i)
    out << "  fingertip " << std::left << std::setw(10) << s.fingertip_names[i] << std::right << " ("
        << s.fingertips[i][0] << ", " << s.fingertips[i][1] << ", " << s.fingertips[i][2] << ") m\n";
}

std::string summary_json(const SimulateSummary& s) {
  nlohmann::json j;
  j["physics"] = s.physics;
  j["hand"] = s.hand;
  j["worlds"] = s.worlds;
  j["threads"] = s.threads;
  j["control_steps"] = s.control_steps;
  j["simulated_s"] = s.simulated_s;
  j["wall_s"] = s.wall_s;
  j["physics_steps_per_s"] = s.physics_steps_per_s;
  j["object_z_m"] = {{"start", s.object_start_z}, {"max", s.object_max_z}, {"end", s.object_end_z}};
  j["final_hand_object_contacts"] = s.final_contacts;
  j["max_target_error"] = s.max_target_error;
  for (std::size_t i = 0; i < s.fingertips.size(); ++i) j["fingertips_m"][s.fingertip_names[i]] = s.fingertips[i];
  return j.dump(2) + "\n";
}

}  // namespace dt
