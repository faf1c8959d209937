#include "core/reference_generator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <random>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/object_catalog.hpp"
#include "core/physics.hpp"
#include "core/progress.hpp"
#include "core/scene_builder.hpp"

namespace dt {
namespace {

constexpr int kInstanceAttempts = 6;

// The grasp's palm orientation: palm down (the hand's palm normal along world -z), fingers along
// world +y. For both our hands that keeps the wrist Euler chain away from gimbal lock.
Eigen::Quaterniond palm_down(const HandDescription& hand) {
  const Eigen::Vector3d n = hand.palm_normal.normalized(), f = hand.finger_axis.normalized();
  if (!(n.norm() > 0.5) || !(f.norm() > 0.5) || std::abs(n.dot(f)) > 1e-6)
    throw InputError(hand.plugin_name + ": the hand gives no (or no orthogonal) palm_normal and finger_axis, "
                     "which the grasp synthesis needs (hand ABI 1.1)");
  Eigen::Matrix3d palm, world;
  palm << n, f, n.cross(f);
  const Eigen::Vector3d wn(0, 0, -1), wf(0, 1, 0);
  world << wn, wf, wn.cross(wf);
  return Eigen::Quaterniond(world * palm.transpose()).normalized();
}

double smooth(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

double uniform(std::mt19937_64& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

struct Motion {
  std::string type;
  double height = 0.1;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  double angle = 0;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double radius = 0, turns = 1;
};

Motion sample_motion(const std::string& type, std::mt19937_64& rng) {
  Motion m;
  m.type = type;
  m.height = uniform(rng, 0.08, 0.18);
  const double heading = uniform(rng, -M_PI, M_PI);
  const double distance = uniform(rng, 0.06, 0.15);
  m.shift = distance * Eigen::Vector2d(std::cos(heading), std::sin(heading));
  if (type == "lift_rotate") {
    m.angle = uniform(rng, 0.5, 1.4) * (uniform(rng, 0, 1) < 0.5 ? -1 : 1);
    m.axis = Eigen::Vector3d::UnitZ();
  } else if (type == "pour") {
    m.angle = uniform(rng, 1.0, 1.75) * (uniform(rng, 0, 1) < 0.5 ? -1 : 1);
    m.axis = uniform(rng, 0, 1) < 0.5 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  } else if (type == "stir") {
    m.height = uniform(rng, 0.04, 0.08);
    m.radius = uniform(rng, 0.03, 0.06);
    m.turns = uniform(rng, 1.0, 2.0);
  }
  return m;
}

// The object's pose at manipulation phase s in [0, 1], from its pose at the grasp.
Pose motion_pose(const Motion& m, const Pose& start, double s) {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  double angle = 0;
  if (m.type == "lift") {
    d.z() = m.height * smooth(s / 0.5);
  } else if (m.type == "lift_move") {
    d.z() = m.height * smooth(s / 0.4);
    d.head<2>() = m.shift * smooth((s - 0.4) / 0.6);
  } else if (m.type == "lift_rotate") {
    d.z() = m.height * smooth(s / 0.4);
    angle = m.angle * smooth((s - 0.4) / 0.6);
  } else if (m.type == "pour") {
    d.z() = m.height * smooth(s / 0.3);
    angle = m.angle * (smooth((s - 0.3) / 0.35) - smooth((s - 0.65) / 0.35));
  } else if (m.type == "stir") {
    d.z() = m.height * smooth(s / 0.25);
    const double phi = 2 * M_PI * m.turns * smooth((s - 0.25) / 0.75);
    d.x() = m.radius * (std::cos(phi) - 1);
    d.y() = m.radius * std::sin(phi);
  } else if (m.type == "place") {
    d.z() = m.height * (smooth(s / 0.3) - smooth((s - 0.7) / 0.3));
    d.head<2>() = m.shift * smooth((s - 0.3) / 0.4);
  } else {
    throw ConfigError("unknown motion '" + m.type + "'");
  }
  return {start.position + d, (Eigen::Quaterniond(Eigen::AngleAxisd(angle, m.axis)) * start.rotation).normalized()};
}

Pose palm_pose(const double* q) { return {Eigen::Vector3d(q[0], q[1], q[2]), quat_from_wrist_euler(q[3], q[4], q[5])}; }

struct Instance {
  ObjectModel object;
  GraspResult grasp;
};

Reference make_reference(const Experiment& e, const Instance& inst, const std::string& name, const std::string& split,
                         const Motion& motion, std::size_t frames, std::mt19937_64& rng) {
  const GenerateConfig& g = e.config.generate;
  const std::size_t D = e.scene.dof_count();
  const std::vector<double> lower = e.scene.dof_lower(), upper = e.scene.dof_upper();
  Reference r;
  r.name = name;
  r.object_id = inst.object.id;
  r.motion = motion.type;
  r.split = split;
  r.fps = 1.0 / (e.scene.timestep_s * e.scene.substeps);
  r.dofs = D;
  r.hand_qpos.resize(frames * D);
  r.object_pos.resize(frames * 3);
  r.object_quat.resize(frames * 4);

  const std::vector<double>& grasp = inst.grasp.hand_qpos;
  std::vector<double> open(D);
  for (std::size_t d = 0; d < D; ++d) open[d] = std::clamp(0.0, lower[d], upper[d]);
  const Pose palm_grasp = palm_pose(grasp.data());
  const Pose relative = inst.grasp.object.inverse() * palm_grasp;  // palm in the object frame
  const std::size_t A = g.approach_frames, C = g.close_frames, M = frames - A - C;
  std::normal_distribution<double> jitter(0.0, 1.0);
  Eigen::Vector3d euler(grasp[3], grasp[4], grasp[5]);

  for (std::size_t t = 0; t < frames; ++t) {
    Pose object = inst.grasp.object;
    Pose palm = palm_grasp;
    double close = 1.0;
    if (t < A) {
      const double s = smooth(static_cast<double>(t) / static_cast<double>(A));
      palm.position = palm_grasp.position + (1 - s) * Eigen::Vector3d(0, 0, 0.08);
      close = 0.0;
    } else if (t < A + C) {
      close = smooth(static_cast<double>(t - A + 1) / static_cast<double>(C));
    } else {
      object = motion_pose(motion, inst.grasp.object, static_cast<double>(t - A - C) / static_cast<double>(M - 1));
      palm = object * relative;
    }
    if (t >= A && g.penetration > 0) palm.position += g.penetration * (palm.rotation * Eigen::Vector3d::UnitX());
    double* q = r.hand_qpos.data() + t * D;
    euler = wrist_euler_from_quat(palm.rotation, euler);
    for (int k = 0; k < 3; ++k) {
      q[k] = palm.position[k];
      q[3 + k] = euler[k];
    }
    for (std::size_t d = 6; d < D; ++d) q[d] = open[d] + close * (grasp[d] - open[d]);
    for (std::size_t d = 0; d < D; ++d) {
      if (g.jitter_qpos > 0) q[d] += g.jitter_qpos * jitter(rng);
      q[d] = std::clamp(q[d], lower[d], upper[d]);
    }
    for (int k = 0; k < 3; ++k)
      r.object_pos[3 * t + static_cast<std::size_t>(k)] =
          object.position[k] + (g.jitter_object > 0 ? g.jitter_object * jitter(rng) : 0.0);
    const Eigen::Quaterniond& o = object.rotation;
    const double quat[4] = {o.w(), o.x(), o.y(), o.z()};
    std::copy(quat, quat + 4, r.object_quat.begin() + static_cast<long>(4 * t));
  }
  return r;
}

}  // namespace

const std::vector<std::string>& seen_motions() {
  static const std::vector<std::string> m = {"lift", "lift_move", "lift_rotate", "place"};
  return m;
}

const std::vector<std::string>& novel_motions() {
  static const std::vector<std::string> m = {"pour", "stir"};
  return m;
}

GraspResult synthesise_grasp(const Experiment& e, const ObjectModel& object, const Pose& pose) {
  const Scene scene = build_scene(e.hand, e.config.scene, object, pose);
  auto model = PhysicsModel::compile(e.physics, scene);
  auto world = model->create_world();
  const std::size_t D = scene.dof_count();
  const std::vector<double> lower = scene.dof_lower(), upper = scene.dof_upper();
  const unsigned substeps = scene.substeps;
  const double top = pose.position.z() + object.top_z();
  WorldState state(D, scene.bodies.size());
  GraspResult result;
  result.why = "no attempt";
  // Attempts: how far behind the object the finger bases sit, how high the wrist is, how far the
  // fingers close.
  // The palm's origin `back` behind the object along the fingers; the palm centre (on its inner
  // face) `height` above the object's top, laterally over the object.
  const double backs[] = {0.07, 0.06, 0.08, 0.05};
  const double heights[] = {0.029, 0.019, 0.009, 0.001};
  const double closures[] = {0.6, 0.5, 0.7, 0.8};
  double object_pose[7];
  pose_to7(pose, object_pose);
  const Eigen::Quaterniond rotation = palm_down(e.hand);
  const Eigen::Vector3d euler = wrist_euler_from_quat(rotation, Eigen::Vector3d::Zero());
  const LinkFrame& palm_link = scene.link(e.hand.palm_center.link);
  const Eigen::Vector3d centre = rotation * (palm_link.in_body * e.hand.palm_center.offset);
  for (double height : heights)
    for (double back : backs)
      for (double closure : closures) {
        std::vector<double> q(D), target(D);
        q[0] = pose.position.x() - centre.x();
        q[1] = pose.position.y() - back;
        q[2] = top + height - centre.z();
        for (int k = 0; k < 3; ++k) q[3 + static_cast<std::size_t>(k)] = euler[k];
        for (std::size_t d = 6; d < D; ++d) q[d] = std::clamp(0.0, lower[d], upper[d]);
        world->reset(q, object_pose);
        target = q;
        const int close_steps = 30, settle_steps = 12;
        for (int k = 1; k <= close_steps + settle_steps; ++k) {
          const double s = smooth(static_cast<double>(k) / close_steps);
          for (std::size_t d = 6; d < D; ++d) target[d] = q[d] + s * (lower[d] + closure * (upper[d] - lower[d]) - q[d]);
          world->set_targets(target.data(), D);
          world->step(substeps);
        }
        world->read(state);
        std::set<int> links;
        double penetration = 0;
        for (std::size_t c = 0; c < std::min(state.contact_count, state.contacts.size()); ++c) {
          links.insert(state.contacts[c].hand_body);
          penetration = std::max(penetration, -state.contacts[c].distance);
        }
        GraspResult attempt;
        attempt.hand_qpos = state.hand_qpos;
        attempt.object = pose_from7(state.object_pose);
        attempt.touching_links = links.size();
        attempt.max_penetration = penetration;
        if (links.size() < 2) {
          result.why = "fewer than 2 hand links touch the object";
          continue;
        }
        if (penetration > e.config.generate.max_penetration) {
          result.why = "penetration " + std::to_string(penetration) + " m beyond the tolerance";
          continue;
        }
        // The grasp must hold the object when the wrist rises 8 cm.
        const double z0 = state.object_pose[2];
        for (int k = 1; k <= 42; ++k) {
          target[2] = q[2] + 0.08 * smooth(static_cast<double>(k) / 30);
          world->set_targets(target.data(), D);
          world->step(substeps);
        }
        world->read(state, false);
        if (state.object_pose[2] - z0 < 0.05) {
          result.why = "the grasp does not hold the object when lifted";
          continue;
        }
        attempt.ok = true;
        return attempt;
      }
  return result;
}

ReferenceSet generate_benchmark(const Experiment& e, GenerateReport* report) {
  const auto start = std::chrono::steady_clock::now();
  const GenerateConfig& g = e.config.generate;
  std::mt19937_64 rng(g.seed);
  ReferenceSet set;
  set.hand = e.hand.plugin_name;
  set.dof_names = dof_names(e.hand);

  // Object instances: seen and novel instances of the seen categories, novel-category instances.
  std::map<std::string, std::vector<Instance>> pools;  // "seen", "novel_geometry", "novel_category"
  std::vector<std::pair<std::string, std::string>> wanted;  // (pool, category)
  // Only the pools some split draws from.
  const bool seen = g.train + g.s0 + g.s2 > 0, novel_geometry = g.s1 > 0, novel_category = g.s3 > 0;
  for (const std::string& c : seen_categories()) {
    for (unsigned i = 0; seen && i < g.instances_seen; ++i) wanted.emplace_back("seen", c);
    for (unsigned i = 0; novel_geometry && i < g.instances_novel; ++i) wanted.emplace_back("novel_geometry", c);
  }
  for (const std::string& c : novel_categories())
    for (unsigned i = 0; novel_category && i < g.instances_novel; ++i) wanted.emplace_back("novel_category", c);
  GenerateReport rep;
  Progress progress("grasps", static_cast<long>(wanted.size()), "objects");
  std::map<std::string, int> counters;
  for (std::size_t w = 0; w < wanted.size(); ++w) {
    const std::string& pool = wanted[w].first;
    const std::string& category = wanted[w].second;
    std::ostringstream id;
    id << category << "_" << std::setw(2) << std::setfill('0') << counters[category]++;
    // A category's instance whose grasp fails is redrawn (a few times) with new dimensions.
    Instance inst;
    for (int attempt = 0; attempt < kInstanceAttempts && !inst.grasp.ok; ++attempt) {
      inst.object = make_object(category, id.str(), e.config.scene.object.density, rng);
      const Pose rest{Eigen::Vector3d(0, 0, e.config.scene.table.height - inst.object.bottom_z() + 1e-4),
                      Eigen::Quaterniond::Identity()};
      inst.grasp = synthesise_grasp(e, inst.object, rest);
      ++rep.objects;
      if (!inst.grasp.ok) {
        ++rep.rejected_objects;
        log::write(log::Level::info, "generate", "object " + id.str() + " redrawn: " + inst.grasp.why);
      }
    }
    progress.update(static_cast<long>(w + 1));
    if (!inst.grasp.ok) {
      log::write(log::Level::warning, "generate", "no graspable " + category + " after " +
                                                      std::to_string(kInstanceAttempts) + " draws: " + inst.grasp.why);
      continue;
    }
    set.objects[inst.object.id] = inst.object;
    pools[pool].push_back(std::move(inst));
  }
  progress.finish();

  struct SplitPlan {
    const char* name;
    unsigned count;
    const char* pool;
    const std::vector<std::string>* motions;
  };
  const SplitPlan plans[] = {{"train", g.train, "seen", &seen_motions()},
                             {"S0", g.s0, "seen", &seen_motions()},
                             {"S1", g.s1, "novel_geometry", &seen_motions()},
                             {"S2", g.s2, "seen", &novel_motions()},
                             {"S3", g.s3, "novel_category", &novel_motions()}};
  for (const SplitPlan& plan : plans) {
    const std::vector<Instance>& pool = pools[plan.pool];
    if (plan.count > 0 && pool.empty())
      throw Error(std::string("generate: no usable object for split ") + plan.name + " (every grasp failed)");
    for (unsigned i = 0; i < plan.count; ++i) {
      const Instance& inst = pool[std::uniform_int_distribution<std::size_t>(0, pool.size() - 1)(rng)];
      const std::string& type =
          (*plan.motions)[std::uniform_int_distribution<std::size_t>(0, plan.motions->size() - 1)(rng)];
      const Motion motion = sample_motion(type, rng);
      const std::size_t frames = std::uniform_int_distribution<std::size_t>(g.frames_min, g.frames_max)(rng);
      std::ostringstream name;
      name << plan.name << "_" << std::setw(4) << std::setfill('0') << i << "_" << inst.object.category << "_" << type;
      set.sequences.push_back(make_reference(e, inst, name.str(), plan.name, motion, frames, rng));
    }
  }
  std::sort(set.sequences.begin(), set.sequences.end(),
            [](const Reference& a, const Reference& b) { return a.name < b.name; });
  rep.sequences = set.sequences.size();
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report) *report = rep;
  return set;
}

}  // namespace dt
