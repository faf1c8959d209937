#include "core/references/reference_generator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <random>
#include <set>
#include <sstream>

#include "core/adapters/physics.hpp"
#include "core/common/error.hpp"
#include "core/common/log.hpp"
#include "core/common/progress.hpp"
#include "core/data/static_floor.hpp"
#include "core/scene/kinematics.hpp"
#include "core/scene/object_catalog.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/task/metrics.hpp"

namespace dt {
namespace {

constexpr int kInstanceAttempts = 6;
constexpr int kMotionAttempts = 40;
constexpr int kSettleSteps = 12;  // control steps a closed hand settles
constexpr double kMaxInPlaceTilt = 20 * M_PI / 180;  // settle_in_place: the most a grasp's closing may tip the object
constexpr double kMaxTurnSlip = 0.03;  // m the object's centre may move in the hand during that test before it counts as lost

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


// A motion is a chain of segments; each moves the object by `offset` and turns it by `rotation`
// (world frame, about its own centre) with a smooth-step profile, plus an optional horizontal
// circle (stirring), then holds for `hold_s`. Segments run one after the other from the grasp.
struct Segment {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  Eigen::AngleAxisd rotation{0.0, Eigen::Vector3d::UnitZ()};
  double circle_radius = 0, circle_turns = 0;
  double duration_s = 1, hold_s = 0;
};

struct Motion {
  std::string type;
  std::vector<Segment> segments;
  double duration_s() const {
    double t = 0;
    for (const Segment& s : segments) t += s.duration_s + s.hold_s;
    return t;
  }
};

Eigen::Vector3d horizontal(double heading) { return Eigen::Vector3d(std::cos(heading), std::sin(heading), 0); }

class MotionSampler {
 public:
  MotionSampler(const GenerateConfig& g, double table_half_extent, std::mt19937_64& rng)
      : g_(g), place_max_(std::max(0.0, table_half_extent - 0.12)), rng_(rng) {}

  Motion sample(const std::string& type) {
    Motion m;
    m.type = type;
    const double deg = M_PI / 180.0;
    const double rot_lo = g_.rotation_deg[0] * deg, rot_hi = g_.rotation_deg[1] * deg;
    if (type == "lift") {
      m.segments = {up(range(g_.lift_m))};
    } else if (type == "carry") {
      m.segments = {up(uniform(0.5, 0.75) * g_.lift_m[0]), move(range(g_.carry_m))};
    } else if (type == "turn") {  // an in-hand turn about the vertical
      m.segments = {up(range(g_.lift_m)), turn(Eigen::Vector3d::UnitZ(), signed_angle(rot_lo, rot_hi))};
    } else if (type == "place") {  // to a new resting pose: carried, turned, set down
      const double h = uniform(0.4, 0.6) * g_.lift_m[0];
      Segment carry = move(uniform(std::min(g_.carry_m[0], place_max_), std::min(g_.carry_m[1], place_max_)));
      const Segment yaw = turn(Eigen::Vector3d::UnitZ(), signed_angle(rot_lo, rot_hi));
      carry.rotation = yaw.rotation;
      carry.duration_s = std::max(carry.duration_s, yaw.duration_s);
      m.segments = {up(h), carry, up(-h)};
    } else if (type == "chain") {  // a lift, then two or three carries and turns in a random order
      m.segments = {up(range(g_.lift_m))};
      const int links = 2 + static_cast<int>(uniform(0, 1) < 0.5);
      for (int k = 0; k < links; ++k)
        m.segments.push_back(uniform(0, 1) < 0.5 ? move(range(g_.carry_m) / links * 1.5)
                                                 : turn(Eigen::Vector3d::UnitZ(), signed_angle(rot_lo, rot_hi)));
    } else if (type == "pour") {  // tip about a horizontal axis, hold, tip most of the way back
      const Eigen::Vector3d axis = horizontal(uniform(-M_PI, M_PI));
      const double angle = uniform(std::max(rot_lo, std::min(90 * deg, rot_hi)), std::max(rot_lo, 0.85 * rot_hi));
      m.segments = {up(range(g_.lift_m)), turn(axis, angle), turn(axis, -uniform(0.5, 1.0) * angle)};
    } else if (type == "flip") {  // turned over about a horizontal axis
      m.segments = {up(range(g_.lift_m)),
                    turn(horizontal(uniform(-M_PI, M_PI)), signed_angle(std::max(rot_lo, 0.8 * rot_hi), rot_hi))};
    } else if (type == "stir") {  // tilted, then circled
      Segment stir;
      stir.circle_radius = uniform(0.05, 0.12);
      stir.circle_turns = uniform(1.0, 2.0);
      stir.duration_s = timed(2 * M_PI * stir.circle_radius * stir.circle_turns / 1.5, 0);
      m.segments = {up(range(g_.lift_m)), turn(horizontal(uniform(-M_PI, M_PI)), uniform(0.5, 1.0) * rot_lo), stir};
    } else {
      throw ConfigError("unknown motion '" + type + "'");
    }
    for (Segment& s : m.segments) s.hold_s = uniform(0.2, 0.6);
    return m;
  }

 private:
  double uniform(double lo, double hi) { return lo < hi ? std::uniform_real_distribution<double>(lo, hi)(rng_) : lo; }
  double range(const std::array<double, 2>& r) { return uniform(r[0], r[1]); }
  double signed_angle(double lo, double hi) { return uniform(lo, hi) * (uniform(0, 1) < 0.5 ? -1 : 1); }
  // A segment's duration: its smooth step's peak speed (1.5 x mean) within the limits, with slack.
  double timed(double distance_m, double angle_rad) {
    const double need = 1.5 * std::max(std::abs(distance_m) / g_.max_speed_mps,
                                        std::abs(angle_rad) / (g_.max_angular_speed_dps * M_PI / 180.0));
    return std::max(0.5, need * uniform(1.0, 1.5));
  }
  Segment up(double h) {
    Segment s;
    s.offset = Eigen::Vector3d(0, 0, h);
    s.duration_s = timed(h, 0);
    return s;
  }
  Segment move(double d) {
    Segment s;
    s.offset = d * horizontal(uniform(-M_PI, M_PI));
    s.duration_s = timed(d, 0);
    return s;
  }
  Segment turn(const Eigen::Vector3d& axis, double angle) {
    Segment s;
    s.rotation = Eigen::AngleAxisd(angle, axis.normalized());
    s.duration_s = timed(0, angle);
    return s;
  }

  const GenerateConfig& g_;
  double place_max_;
  std::mt19937_64& rng_;
};

// A world-frame turn's twist about the vertical (swing-twist): the part that leaves an object
// resting on the table as it rests. A half turn about a level axis has none.
Eigen::Quaterniond vertical_part(const Eigen::Quaterniond& turn) {
  const Eigen::Vector2d twist(turn.w(), turn.z());
  return twist.norm() < 1e-9 ? Eigen::Quaterniond::Identity() : Eigen::Quaterniond(twist.x(), 0, 0, twist.y()).normalized();
}

// The object's pose `time_s` after the manipulation starts, from its pose at the grasp.
Pose motion_pose(const Motion& m, const Pose& start, double time_s) {
  Pose p = start;
  double t = time_s;
  for (const Segment& s : m.segments) {
    const double k = smooth(t / s.duration_s);
    p.position += k * s.offset;
    if (s.circle_radius > 0) {
      const double phi = 2 * M_PI * s.circle_turns * k;
      p.position += s.circle_radius * Eigen::Vector3d(std::cos(phi) - 1, std::sin(phi), 0);
    }
    p.rotation = (Eigen::Quaterniond(Eigen::AngleAxisd(k * s.rotation.angle(), s.rotation.axis())) * p.rotation).normalized();
    t -= s.duration_s + s.hold_s;
    if (t <= 0) break;
  }
  return p;
}

// Damped least squares (Levenberg-Marquardt) over the DoF `free` of q within their limits, the
// others held; the Jacobian by forward differences through the engine-free kinematics. `errors`
// maps the bodies' world poses to weighted errors (m). Returns the last errors' norm.
template <class Errors>
double solve_kinematics(const Scene& scene, std::vector<double>& q, const std::vector<std::size_t>& free,
                        const std::vector<double>& lower, const std::vector<double>& upper, const Errors& errors) {
  Eigen::VectorXd r = errors(forward_kinematics(scene, q));
  double damping = 1e-4;
  for (int iteration = 0; iteration < 60; ++iteration) {
    Eigen::MatrixXd J(r.size(), static_cast<Eigen::Index>(free.size()));
    for (std::size_t k = 0; k < free.size(); ++k) {
      std::vector<double> shifted = q;
      const double h = 1e-6;
      shifted[free[k]] += h;
      J.col(static_cast<Eigen::Index>(k)) = (errors(forward_kinematics(scene, shifted)) - r) / h;
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd Jtr = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      const Eigen::VectorXd step =
          (JtJ + damping * Eigen::MatrixXd::Identity(JtJ.rows(), JtJ.cols())).ldlt().solve(-Jtr);
      std::vector<double> next = q;
      for (std::size_t k = 0; k < free.size(); ++k)
        next[free[k]] = std::clamp(q[free[k]] + step[static_cast<Eigen::Index>(k)], lower[free[k]], upper[free[k]]);
      const Eigen::VectorXd rn = errors(forward_kinematics(scene, next));
      if (rn.squaredNorm() < r.squaredNorm()) {
        q = next;
        r = rn;
        damping = std::max(1e-8, damping / 4);
        improved = true;
      } else {
        damping *= 8;
      }
    }
    if (!improved || r.norm() < 1e-5) break;
  }
  return r.norm();
}

Pose palm_pose(const double* q) { return {Eigen::Vector3d(q[0], q[1], q[2]), quat_from_wrist_euler(q[3], q[4], q[5])}; }

struct Instance {
  ObjectModel object;
  Pose rest;  // on the table, before the hand arrives
  GraspResult grasp;
};

// The reference of `motion` on `inst`, `frames` long. `why` says what makes it unusable (empty if
// it is usable): a hand joint the motion needs beyond its limits, the hand below its grasp height.
Reference make_reference(const Experiment& e, const Instance& inst, const std::string& name, const std::string& split,
                         const Motion& motion, std::size_t frames, std::mt19937_64& rng, std::string& why) {
  const GenerateConfig& g = e.config.generate;
  const std::size_t D = e.scene.dof_count();
  std::vector<double> lower = e.scene.dof_lower(), upper = e.scene.dof_upper();
  // Wrist angles stay within one turn of zero whatever the hand allows (its range may span two
  // turns, for retargeting): a benchmark does not change with a hand's wrist range.
  for (std::size_t d = 3; d < 6 && d < D; ++d) {
    lower[d] = std::max(lower[d], -3.14);
    upper[d] = std::min(upper[d], 3.14);
  }
  Reference r;
  r.name = name;
  r.object_id = inst.object.id;
  r.object_symmetry = symmetry_of(inst.object);  // the floor check below measures with it
  r.motion = motion.type;
  r.split = split;
  r.fps = 1.0 / (e.scene.timestep_s * e.scene.substeps);
  r.dofs = D;
  r.hand_qpos.resize(frames * D);
  r.object_pos.resize(frames * 3);
  r.object_quat.resize(frames * 4);

  // The wrist where the grasp put it; the fingers relaxed onto the surface (touching, as a
  // capture's hand does, not squeezing as the synthesised grasp's PD targets do).
  std::vector<double> grasp = inst.grasp.hand_qpos;
  std::copy(inst.grasp.touching_qpos.begin() + 6, inst.grasp.touching_qpos.end(), grasp.begin() + 6);
  std::vector<double> open(D);
  for (std::size_t d = 0; d < D; ++d) open[d] = std::clamp(0.0, lower[d], upper[d]);
  // Where the grasp holds the object. The synthesised grasp's closing shoved it (4-7 cm across
  // the table into the palm, up to 13 mm up) and turned it (a box's median 52 degrees, a hammer's
  // 50). With settle_in_place the object lies where it lay, turned only about the vertical as the
  // grasp turned it (another rest on the table), and the hand comes to it there in the grasp's
  // pose relative to it (over the turns the shape cannot show, the nearest the object's rest): a
  // captured hand closes on the object where it lies.
  Pose palm_grasp = palm_pose(grasp.data());
  Pose settled = inst.grasp.object;
  if (g.settle_in_place) {
    settled.rotation = nearest_equivalent(settled.rotation, inst.rest.rotation, r.object_symmetry);
    const Pose relative = settled.inverse() * palm_grasp;  // palm in the object frame
    const Eigen::Quaterniond yaw = vertical_part(settled.rotation * inst.rest.rotation.conjugate());
    settled = Pose{inst.rest.position, (yaw * inst.rest.rotation).normalized()};
    palm_grasp = settled * relative;
  }
  const Pose relative = settled.inverse() * palm_grasp;
  const std::size_t A = g.approach_frames, C = g.close_frames;
  why.clear();
  std::normal_distribution<double> jitter(0.0, 1.0);
  Eigen::Vector3d euler(grasp[3], grasp[4], grasp[5]);

  for (std::size_t t = 0; t < frames; ++t) {
    // The object rests on the table during the approach, settles into the grasp while the
    // fingers close (in place: lies still), then moves.
    Pose object = g.settle_in_place ? settled : inst.rest;
    Pose palm = palm_grasp;
    double close = 1.0;
    if (t < A) {
      const double s = smooth(static_cast<double>(t) / static_cast<double>(A));
      palm.position = palm_grasp.position + (1 - s) * Eigen::Vector3d(0, 0, 0.08);
      close = 0.0;
    } else if (t < A + C) {
      close = smooth(static_cast<double>(t - A + 1) / static_cast<double>(C));
      if (!g.settle_in_place) {
        object.position = inst.rest.position + close * (settled.position - inst.rest.position);
        object.rotation = inst.rest.rotation.slerp(close, settled.rotation);
      }
    } else {
      object = motion_pose(motion, settled, static_cast<double>(t - A - C) / r.fps);
      palm = object * relative;
      if (palm.position.z() < palm_grasp.position.z() - 1e-6 && why.empty()) why = "the hand would go below its grasp height";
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
      if (d < 6 && (q[d] < lower[d] || q[d] > upper[d]) && why.empty())
        why = "wrist joint " + std::to_string(d) + " would leave its limits";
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
  static const std::vector<std::string> m = {"lift", "carry", "turn", "place", "chain"};
  return m;
}

const std::vector<std::string>& novel_motions() {
  static const std::vector<std::string> m = {"pour", "flip", "stir"};
  return m;
}

GraspResult synthesise_grasp(const Experiment& e, const ObjectModel& object, const Pose& pose, bool sweep_after_pinch) {
  const Scene scene = build_scene(e.hand, e.config.scene, object, pose);
  auto model = PhysicsModel::compile(e.physics, scene);
  auto world = model->create_world();
  const std::size_t D = scene.dof_count();
  const std::vector<double> lower = scene.dof_lower(), upper = scene.dof_upper();
  const unsigned substeps = scene.substeps;
  const double top = pose.position.z() + object.top_z();
  WorldState state(D, scene.bodies.size());
  std::map<std::string, int> failures;  // why the attempts failed, for the message
  int attempts = 0;
  double object_pose[7];
  pose_to7(pose, object_pose);
  const Eigen::Quaterniond rotation = palm_down(e.hand);
  const Eigen::Vector3d euler = wrist_euler_from_quat(rotation, Eigen::Vector3d::Zero());
  const LinkFrame& palm_link = scene.link(e.hand.palm_center.link);
  const Eigen::Vector3d centre = rotation * (palm_link.in_body * e.hand.palm_center.offset);

  // One attempt: the hand stands at `open`; its fingers' targets move smoothly to `closed`'s and
  // settle. The grasp passes if at least two hand links touch the object, none deeper than
  // generate.max_penetration, the closing slid the object at most generate.max_shove, and the
  // grasp (squeezing: its targets are past the contact) holds the object when the wrist rises 8 cm
  // (a higher test loses the thin categories, rods and spoons, whose top-down sweeps this synthesis
  // finds only at the edge).
  const auto close_hand = [&](const std::vector<double>& open, const std::vector<double>& closed, std::vector<double>& target) {
    world->reset(open, object_pose);
    target = open;
    const int close_steps = 30;
    for (int k = 1; k <= close_steps + kSettleSteps; ++k) {
      const double s = smooth(static_cast<double>(k) / close_steps);
      for (std::size_t d = 6; d < D; ++d) target[d] = open[d] + s * (closed[d] - open[d]);
      world->set_targets(target.data(), D);
      world->step(substeps);
    }
  };
  const RotationSymmetry symmetry = symmetry_of(object);
  // From the state the world is in, the wrist's targets `target` holding the grasp (changed:
  // they end where the test leaves them).
  const auto grasp_turn_deg = [&](std::vector<double>& target) {
    world->read(state, false);
    const Pose palm0 = palm_pose(state.hand_qpos.data());
    const Pose object0 = pose_from7(state.object_pose);
    const Pose in_hand = palm0.inverse() * object0;
    const Pose palm_target0 = palm_pose(target.data());
    Eigen::Vector3d euler_near(target[3], target[4], target[5]);
    double most = 0;
    for (const Eigen::Vector3d& axis : {Eigen::Vector3d(Eigen::Vector3d::UnitX()), Eigen::Vector3d(Eigen::Vector3d::UnitY())}) {
      constexpr int kTurnSteps = 36;
      for (int k = 1; k <= 2 * kTurnSteps + kSettleSteps; ++k) {
        const double s = k <= kTurnSteps ? smooth(static_cast<double>(k) / kTurnSteps)
                                         : k <= kTurnSteps + kSettleSteps ? 1.0
                                                                         : 1.0 - smooth(static_cast<double>(k - kTurnSteps - kSettleSteps) / kTurnSteps);
        const Eigen::Quaterniond turn(Eigen::AngleAxisd(s * kGraspTurnTestDeg * M_PI / 180, axis));
        const Eigen::Vector3d position = object0.position + turn * (palm_target0.position - object0.position);
        euler_near = wrist_euler_from_quat(turn * palm_target0.rotation, euler_near);
        for (int j = 0; j < 3; ++j) target[static_cast<std::size_t>(j)] = position[j], target[3 + static_cast<std::size_t>(j)] = euler_near[j];
        world->set_targets(target.data(), D);
        world->step(substeps);
        if (k == kTurnSteps + kSettleSteps) {  // the end of the turn, settled
          world->read(state, false);
          const Pose expected = palm_pose(state.hand_qpos.data()) * in_hand, actual = pose_from7(state.object_pose);
          const bool slipped = (actual.position - expected.position).norm() > kMaxTurnSlip;  // out of the hand: any turn
          most = std::max(most, slipped ? M_PI : symmetric_rotation_angle(expected.rotation, actual.rotation, symmetry));
        }
      }
    }
    return most * 180 / M_PI;
  };
  const auto attempt = [&](const std::vector<double>& open, const std::vector<double>& closed) {
    ++attempts;
    GraspResult result;
    std::vector<double> target(D);
    close_hand(open, closed, target);
    world->read(state);
    std::set<int> links;
    double penetration = 0;
    for (std::size_t c = 0; c < std::min(state.contact_count, state.contacts.size()); ++c) {
      links.insert(state.contacts[c].hand_body);
      penetration = std::max(penetration, -state.contacts[c].distance);
    }
    result.hand_qpos = state.hand_qpos;
    result.object = pose_from7(state.object_pose);
    result.touching_links = links.size();
    result.max_penetration = penetration;
    result.shove_m = (result.object.position - pose.position).head<2>().norm();
    if (links.size() < 2) {
      ++failures["fewer than 2 hand links touch the object"];
      return result;
    }
    if (penetration > e.config.generate.max_penetration) {
      ++failures["penetration beyond generate.max_penetration"];
      return result;
    }
    if (e.config.generate.max_shove > 0 && result.shove_m > e.config.generate.max_shove) {
      ++failures["the closing slides the object further than generate.max_shove"];
      return result;
    }
    if (e.config.generate.settle_in_place) {
      // The reference lays the object back flat and turns the hand with it: a closing that tipped
      // the object far (over its symmetries) would bring the hand in through the table.
      const Eigen::Quaterniond tipped =
          nearest_equivalent(result.object.rotation, pose.rotation, symmetry) * pose.rotation.conjugate();
      if (rotation_angle(tipped, vertical_part(tipped)) > kMaxInPlaceTilt) {
        ++failures["the closing tips the object over (generate.settle_in_place)"];
        return result;
      }
    }
    const double z0 = state.object_pose[2], rise = 0.08;
    for (int k = 1; k <= 48; ++k) {
      target[2] = open[2] + rise * smooth(static_cast<double>(k) / 36);
      world->set_targets(target.data(), D);
      world->step(substeps);
    }
    world->read(state, false);
    if (state.object_pose[2] - z0 < rise - 0.03) {
      ++failures["the grasp does not hold the object when lifted"];
      return result;
    }
    // The lifted grasp turned about the object's centre, kGraspTurnTestDeg about each horizontal axis
    // (the benchmark's turns, pours and flips are 60-180 deg): how far the object turns in the
    // hand (over its symmetries), the most at the end of either turn. A grasp that holds only
    // against gravity lets an elongated or flat object pivot between the fingers.
    result.turn_deg = grasp_turn_deg(target);
    if (e.config.generate.max_grasp_turn_deg > 0 && result.turn_deg > e.config.generate.max_grasp_turn_deg) {
      ++failures["the object turns in the hand further than generate.max_grasp_turn_deg"];
      return result;
    }
    // The touching hand: closed the same way again, then the fingers' targets follow where they
    // stand, so the contacts push them back until they rest on the surface with (almost) no
    // squeeze, as a capture's fingers do.
    close_hand(open, closed, target);
    WorldState touching(D, scene.bodies.size());
    world->read(touching, false);
    for (int k = 0; k < kSettleSteps; ++k) {
      world->set_targets(touching.hand_qpos.data(), D);
      world->step(substeps);
      world->read(touching, false);
    }
    result.touching_qpos = touching.hand_qpos;
    result.ok = true;
    return result;
  };
  // Whether the hand at q, held there for a control step, overlaps the object (or the table) by
  // more than generate.max_penetration.
  const auto starts_inside = [&](const std::vector<double>& q) {
    world->reset(q, object_pose);
    world->set_targets(q.data(), D);
    world->step(substeps);
    world->read(state);
    for (std::size_t c = 0; c < std::min(state.contact_count, state.contacts.size()); ++c)
      if (-state.contacts[c].distance > e.config.generate.max_penetration) return true;
    return state.contact_count > state.contacts.size();
  };
  // The open hand: palm down, fingers straight (or as near as their limits allow).
  std::vector<double> open(D);
  for (int k = 0; k < 3; ++k) open[3 + static_cast<std::size_t>(k)] = euler[k];
  for (std::size_t d = 6; d < D; ++d) open[d] = std::clamp(0.0, lower[d], upper[d]);
  // The fingers `closure` of their range closed, the wrist where q has it.
  const auto closed_to = [&](std::vector<double> q, double closure) {
    for (std::size_t d = 6; d < D; ++d) q[d] = lower[d] + closure * (upper[d] - lower[d]);
    return q;
  };

  if (e.config.generate.grasp == "pinch") {
    // pinch: the thumb's tip on one side of the object, the other fingertips on the opposite side,
    // all at one height, found by inverse kinematics (the wrist's position and the fingers; the
    // palm stays down). First with the palm resting on the object's top, whose contact stops the
    // object turning about the line between the tips; then, where the fingers cannot reach that
    // far, with the palm above it. The hand opens from there until the tips stand `kClearance` off
    // the surface, and its targets close to `squeeze` inside it.
    constexpr double kClearance = 0.03;
    std::vector<std::size_t> thumb, fingers;
    for (std::size_t i = 0; i < e.hand.fingertips.size(); ++i) (e.hand.fingertips[i].name == "thumb" ? thumb : fingers).push_back(i);
    if (thumb.size() != 1 || fingers.empty())
      throw InputError(e.hand.plugin_name + ": generate.grasp pinch needs one fingertip named \"thumb\" and at least one other");
    std::vector<std::size_t> wrist_and_fingers = {0, 1, 2}, fingers_only;
    for (std::size_t d = 6; d < D; ++d) wrist_and_fingers.push_back(d), fingers_only.push_back(d);
    // Thumb to fingers: along the fingers, across the palm either way, and the diagonals between.
    const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                    Eigen::Vector3d(1, 1, 0).normalized(), Eigen::Vector3d(-1, 1, 0).normalized()};
    const double squeezes[] = {0.01, 0.02};
    struct Placement {
      bool palm_on_top;
      Eigen::Vector3d axis;
      double fraction;  // the tips' height, this share of the way from the object's centre to its top
    };
    std::vector<Placement> placements;
    for (const Eigen::Vector3d& axis : axes) placements.push_back({true, axis, 0.0});
    for (const double fraction : {0.0, 0.4})
      for (const Eigen::Vector3d& axis : axes) placements.push_back({false, axis, fraction});
    for (const auto& [palm_on_top, axis, fraction] : placements) {
      const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(axis);
      const Eigen::Vector3d c = pose.position;
      const double z = c.z() + fraction * (top - c.z());
      const double far = c.dot(axis) + object.extent(pose.rotation.conjugate() * axis);
      const double near = c.dot(axis) - object.extent(-(pose.rotation.conjugate() * axis));
      // The tips `gap` outside the surface (negative: inside it).
      const auto errors_at = [&](double gap) {
        return [&, gap](const std::vector<Pose>& bodies) {
          Eigen::VectorXd r(static_cast<Eigen::Index>(2 + 2 * fingers.size() + 2 + 1));
          const auto tip = [&](std::size_t i) {
            return link_point(scene, bodies, e.hand.fingertips[i].link, e.hand.fingertips[i].offset);
          };
          const Eigen::Vector3d t = tip(thumb[0]);
          Eigen::Index k = 0;
          r[k++] = t.dot(axis) - (near - gap);
          r[k++] = t.z() - z;
          Eigen::Vector3d mean = Eigen::Vector3d::Zero();
          for (std::size_t f : fingers) {
            const Eigen::Vector3d p = tip(f);
            mean += p / static_cast<double>(fingers.size());
            r[k++] = p.dot(axis) - (far + gap);
            r[k++] = p.z() - z;
          }
          r[k++] = t.dot(across) - c.dot(across);       // the thumb opposite the fingers' middle,
          r[k++] = mean.dot(across) - c.dot(across);    // both across the object's centre
          const Eigen::Vector3d palm = link_point(scene, bodies, e.hand.palm_center.link, e.hand.palm_center.offset);
          r[k++] = palm_on_top ? palm.z() - (top + 0.002) : 10 * std::max(0.0, top + 0.01 - palm.z());
          return r;
        };
      };
      std::vector<double> grasp = closed_to(open, 0.3);
      grasp[0] = c.x() - centre.x();
      grasp[1] = c.y() - centre.y();
      grasp[2] = top + 0.03 - centre.z();
      if (solve_kinematics(scene, grasp, wrist_and_fingers, lower, upper, errors_at(0.0)) > 0.01) {
        ++failures["the fingertips cannot reach opposite sides"];
        ++attempts;
        continue;
      }
      std::vector<double> pre = grasp;
      solve_kinematics(scene, pre, fingers_only, lower, upper, errors_at(kClearance));
      if (starts_inside(pre)) {
        ++failures["the open hand starts inside the object"];
        ++attempts;
        continue;
      }
      for (double squeeze : squeezes) {
        std::vector<double> closed = grasp;
        solve_kinematics(scene, closed, fingers_only, lower, upper, errors_at(-squeeze));
        GraspResult result = attempt(pre, closed);
        result.kind = "pinch";
        if (result.ok) return result;
      }
    }
  }
  // sweep (and pinch where no pinch holds, if sweep_after_pinch): the palm's origin `back` behind
  // the object along the fingers, the palm centre (on its inner face) `height` above the object's
  // top, laterally over the object; the fingers swept onto it to `closure` of their range.
  if (e.config.generate.grasp == "sweep" || sweep_after_pinch) {
    const double backs[] = {0.07, 0.06, 0.08, 0.05};
    const double heights[] = {0.029, 0.019, 0.009, 0.001};
    const double closures[] = {0.6, 0.5, 0.7, 0.8};
    for (double height : heights)
      for (double back : backs)
        for (double closure : closures) {
          std::vector<double> q = open;
          q[0] = pose.position.x() - centre.x();
          q[1] = pose.position.y() - back;
          q[2] = top + height - centre.z();
          GraspResult result = attempt(q, closed_to(q, closure));
          result.kind = "sweep";
          if (result.ok) return result;
        }
  }
  GraspResult result;
  result.why = "of " + std::to_string(attempts) + " attempts:";
  for (const auto& [why, n] : failures) result.why += " " + std::to_string(n) + " " + why + ";";
  result.why.pop_back();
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
  std::map<std::string, std::vector<Instance>> pools;  // "seen", "val", "novel_geometry", "novel_category"
  std::vector<std::pair<std::string, std::string>> wanted;  // (pool, category)
  // Only the pools some split draws from.
  const bool seen = g.train + g.s0 + g.s2 > 0, novel_geometry = g.s1 > 0, novel_category = g.s3 > 0;
  for (const std::string& c : seen_categories()) {
    for (unsigned i = 0; seen && i < g.instances_seen; ++i) wanted.emplace_back("seen", c);
    for (unsigned i = 0; g.val > 0 && i < g.instances_val; ++i) wanted.emplace_back("val", c);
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
      inst.rest = {Eigen::Vector3d(0, 0, e.config.scene.table.height - inst.object.bottom_z() + 1e-4),
                   Eigen::Quaterniond::Identity()};
      // A pinch that holds is looked for on new instances before the last one may take a sweep.
      inst.grasp = synthesise_grasp(e, inst.object, inst.rest, attempt + 1 == kInstanceAttempts);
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
    rep.grasp_shove_m.push_back(inst.grasp.shove_m);
    rep.grasp_turn_deg.push_back(inst.grasp.turn_deg);
    rep.grasp_kinds[inst.grasp.kind].push_back(inst.object.id);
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
                             {"val", g.val, "val", &seen_motions()},
                             {"S0", g.s0, "seen", &seen_motions()},
                             {"S1", g.s1, "novel_geometry", &seen_motions()},
                             {"S2", g.s2, "seen", &novel_motions()},
                             {"S3", g.s3, "novel_category", &novel_motions()}};
  MotionSampler sampler(g, std::min(e.config.scene.table.half_extent[0], e.config.scene.table.half_extent[1]), rng);
  const double fps = 1.0 / (e.scene.timestep_s * e.scene.substeps);
  for (const SplitPlan& plan : plans) {
    const std::vector<Instance>& pool = pools[plan.pool];
    if (plan.count > 0 && pool.empty())
      throw Error(std::string("generate: no usable object for split ") + plan.name + " (every grasp failed)");
    for (unsigned i = 0; i < plan.count; ++i) {
      const std::size_t drawn = std::uniform_int_distribution<std::size_t>(0, pool.size() - 1)(rng);
      const std::string& type =
          (*plan.motions)[std::uniform_int_distribution<std::size_t>(0, plan.motions->size() - 1)(rng)];
      // A motion the hand cannot follow, that does not fit frames_max, or that an object left on
      // the table would pass as tracked, is drawn again; an instance whose grasp cannot follow any
      // draw of it (its wrist would leave its limits) hands the sequence to the pool's next one.
      std::string why;
      for (std::size_t k = 0; k < pool.size(); ++k) {
        const Instance& inst = pool[(drawn + k) % pool.size()];
        std::ostringstream name;
        name << plan.name << "_" << std::setw(4) << std::setfill('0') << i << "_" << inst.object.category << "_" << type;
        for (int attempt = 0; attempt < kMotionAttempts; ++attempt) {
          const Motion motion = sampler.sample(type);
          const double hold_s = std::uniform_real_distribution<double>(0.3, 1.0)(rng);
          const std::size_t frames = std::max<std::size_t>(
              g.frames_min, g.approach_frames + g.close_frames + static_cast<std::size_t>(std::ceil((motion.duration_s() + hold_s) * fps)));
          if (frames > g.frames_max) {
            why = "longer than generate.frames_max (" + std::to_string(frames) + " frames)";
          } else {
            Reference r = make_reference(e, inst, name.str(), plan.name, motion, frames, rng, why);
            if (why.empty()) {
              const SequenceMetrics floor = static_object_metrics(r, default_thresholds());
              if (std::any_of(floor.success.begin(), floor.success.end(), [](bool b) { return b; }))
                why = "an object left on the table would pass it";
            }
            if (why.empty()) {
              set.sequences.push_back(std::move(r));
              break;
            }
          }
          ++rep.redrawn_motions[why.substr(0, why.find(" ("))];
        }
        if (why.empty()) break;
        log::write(log::Level::warning, "generate", "no usable " + type + " motion for " + inst.object.id + " in " +
                                                        std::to_string(kMotionAttempts) + " draws (the last: " + why +
                                                        "); the sequence takes another instance");
      }
      if (!why.empty())
        throw Error("generate: no usable " + type + " motion for any " + std::string(plan.pool) + " object (split " +
                    plan.name + ") in " + std::to_string(kMotionAttempts) + " draws each; the last: " + why +
                    " (see generate.lift_m, carry_m, rotation_deg, frames_max)");
    }
  }
  std::sort(set.sequences.begin(), set.sequences.end(),
            [](const Reference& a, const Reference& b) { return a.name < b.name; });
  rep.sequences = set.sequences.size();
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report) *report = rep;
  return set;
}

std::vector<MotionStatistics> motion_statistics(const ReferenceSet& refs) {
  std::vector<MotionStatistics> out;
  for (const std::string& split : refs.split_names()) {
    MotionStatistics m;
    m.split = split;
    const std::vector<const Reference*> sequences = refs.split(split);
    m.sequences = sequences.size();
    m.floor_success.assign(default_thresholds().size(), 0.0);
    for (const Reference* r : sequences) {
      const Pose first = r->object_pose(0);
      double max_d = 0, sum_d = 0, max_r = 0, sum_r = 0;
      for (std::size_t t = 1; t < r->frames(); ++t) {
        const Pose p = r->object_pose(t);
        const double d = (p.position - first.position).norm(), a = rotation_angle(p.rotation, first.rotation);
        max_d = std::max(max_d, d);
        max_r = std::max(max_r, a);
        sum_d += d;
        sum_r += a;
      }
      const double n = std::max<double>(1.0, static_cast<double>(r->frames()) - 1);
      m.duration_s.push_back(static_cast<double>(r->frames()) / r->fps);
      m.max_distance_m.push_back(max_d);
      m.mean_distance_m.push_back(sum_d / n);
      m.max_rotation_rad.push_back(max_r);
      m.mean_rotation_rad.push_back(sum_r / n);
      if (r->dofs >= 6) {
        const SequenceMetrics floor = static_object_metrics(*r, default_thresholds());
        for (std::size_t k = 0; k < floor.success.size(); ++k) m.floor_success[k] += floor.success[k] ? 1.0 : 0.0;
      }
    }
    for (double& v : m.floor_success) v = m.sequences ? 100.0 * v / static_cast<double>(m.sequences) : 0.0;
    out.push_back(std::move(m));
  }
  return out;
}

void print_motion_statistics(const std::vector<MotionStatistics>& stats, std::ostream& out) {
  const auto spread = [](std::vector<double> v, double scale, int digits = 0) {
    std::ostringstream s;
    if (v.empty()) return std::string("-");
    std::sort(v.begin(), v.end());
    s << std::fixed << std::setprecision(digits) << scale * v.front() << "/" << scale * v[v.size() / 2] << "/"
      << scale * v.back();
    return s.str();
  };
  const double cm = 100, deg = 180 / M_PI;
  out << "motions per split (min/median/max over sequences; distance and rotation from the first frame's pose; "
         "floor: success of the object left at its first pose, %)\n"
      << std::left << std::setw(7) << "split" << std::right << std::setw(6) << "seqs" << std::setw(13) << "length(s)"
      << std::setw(15) << "max dist(cm)" << std::setw(15) << "mean dist(cm)" << std::setw(15) << "max rot(deg)"
      << std::setw(15) << "mean rot(deg)";
  for (const SuccessThreshold& t : default_thresholds()) out << std::setw(22) << ("floor " + threshold_label(t));
  out << "\n";
  for (const MotionStatistics& m : stats) {
    out << std::left << std::setw(7) << m.split << std::right << std::setw(6) << m.sequences << std::setw(13)
        << spread(m.duration_s, 1, 1)
        << std::setw(15) << spread(m.max_distance_m, cm) << std::setw(15) << spread(m.mean_distance_m, cm)
        << std::setw(15) << spread(m.max_rotation_rad, deg) << std::setw(15) << spread(m.mean_rotation_rad, deg)
        << std::fixed << std::setprecision(1);
    for (double f : m.floor_success) out << std::setw(22) << f;
    out << "\n";
  }
}

}  // namespace dt
