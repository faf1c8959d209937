#include "core/references/retarget.hpp"

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>

#include "core/common/error.hpp"
#include "core/scene/scene_builder.hpp"

#include <algorithm>

namespace dt {
namespace {

constexpr int kDofs = 22;  // 6 wrist + 16 finger joints: both our hands (Ceres wants it fixed)
constexpr std::size_t kMaxPoints = 32;  // keypoint links (MANO has 21 keypoints)

template <class T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <class T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

}  // namespace

// The hand's kinematic tree, for forward kinematics on doubles and on Ceres' Jets alike.
struct Retargeter::Chain {
  struct Link {
    int parent;
    Eigen::Vector3d pos;
    Eigen::Matrix3d rot;
    int type;
    Eigen::Vector3d axis;
    int dof;
  };
  struct Point {
    int link;
    Eigen::Vector3d offset;  // in the link's body frame
    int keypoint;
    double weight;
  };
  std::vector<Link> links;
  std::vector<Point> points;
  std::vector<int> keypoints;
  std::vector<double> lower, upper, initial;
  int wrist_keypoint = -1;

  template <class T>
  void points_at(const T* q, T* out) const {
    std::vector<Mat3<T>> R(links.size());
    std::vector<Vec3<T>> p(links.size());
    for (std::size_t i = 0; i < links.size(); ++i) {
      const Link& l = links[i];
      Mat3<T> local = l.rot.cast<T>();
      Vec3<T> origin = l.pos.cast<T>();
      if (l.type == DT_JOINT_REVOLUTE) {
        const T a = q[l.dof];
        const Vec3<T> k = l.axis.cast<T>();
        Mat3<T> K;
        K << T(0), -k.z(), k.y(), k.z(), T(0), -k.x(), -k.y(), k.x(), T(0);
        local = local * (Mat3<T>::Identity() + sin(a) * K + (T(1) - cos(a)) * K * K);
      } else if (l.type == DT_JOINT_PRISMATIC) {
        origin += local * (l.axis.cast<T>() * q[l.dof]);
      }
      if (l.parent < 0) {
        R[i] = local;
        p[i] = origin;
      } else {
        R[i] = R[static_cast<std::size_t>(l.parent)] * local;
        p[i] = p[static_cast<std::size_t>(l.parent)] + R[static_cast<std::size_t>(l.parent)] * origin;
      }
    }
    for (std::size_t j = 0; j < points.size(); ++j) {
      const Vec3<T> w = p[static_cast<std::size_t>(points[j].link)] + R[static_cast<std::size_t>(points[j].link)] * points[j].offset.cast<T>();
      for (int k = 0; k < 3; ++k) out[3 * j + static_cast<std::size_t>(k)] = w[k];
    }
  }
};

namespace {

// What changes from frame to frame; the cost functions read it, so one Problem serves a sequence.
struct Frame {
  std::vector<double> target;  // correspondences x 3, already scaled
  Eigen::Matrix3d world_to_object = Eigen::Matrix3d::Identity();
  Eigen::Vector3d object_position = Eigen::Vector3d::Zero();
  double smoothness = 0;  // sqrt(lambda); 0 on the first frame
  std::vector<double> previous;
};

// The keypoint term and, with an object, the penetration term: one forward kinematics for both.
struct HandCost {
  const Retargeter::Chain* chain;
  const Frame* frame;
  const ObjectSdf* sdf;  // null: no penetration residuals
  double penetration, clearance;
  template <class T>
  bool operator()(const T* q, T* residual) const {
    T points[3 * kMaxPoints];
    chain->points_at(q, points);
    const std::size_t M = chain->points.size();
    for (std::size_t j = 0; j < M; ++j) {
      const double w = std::sqrt(chain->points[j].weight);
      for (std::size_t k = 0; k < 3; ++k) residual[3 * j + k] = w * (points[3 * j + k] - frame->target[3 * j + k]);
    }
    if (!sdf) return true;
    const Mat3<T> R = frame->world_to_object.cast<T>();
    const Vec3<T> o = frame->object_position.cast<T>();
    for (std::size_t j = 0; j < M; ++j) {
      const Vec3<T> p(points[3 * j], points[3 * j + 1], points[3 * j + 2]);
      const T depth = T(clearance) - (*sdf)(Vec3<T>(R * (p - o)));
      residual[3 * M + j] = depth > T(0) ? T(penetration) * depth : T(0);
    }
    return true;
  }
};

struct SmoothnessCost {
  const Frame* frame;
  template <class T>
  bool operator()(const T* q, T* residual) const {
    for (int d = 0; d < kDofs; ++d)
      residual[d] = frame->smoothness * (q[d] - frame->previous[static_cast<std::size_t>(d)]);
    return true;
  }
};

}  // namespace

Retargeter::Retargeter(const Scene& scene, const HandDescription& hand, RetargetOptions options)
    : chain_(std::make_unique<Chain>()), options_(options) {
  if (scene.dof_count() != kDofs)
    throw Error(hand.plugin_name + ": retargeting needs a hand of 22 DoF (6 wrist + 16 finger joints); this one has " +
                std::to_string(scene.dof_count()));
  if (hand.mano.empty()) throw Error(hand.plugin_name + ": the hand declares no MANO keypoint correspondences");
  if (hand.mano.size() > kMaxPoints)
    throw Error(hand.plugin_name + ": more than " + std::to_string(kMaxPoints) + " MANO keypoint correspondences");
  std::vector<int> link_of(scene.bodies.size(), -1);
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const Body& b = scene.bodies[i];
    if (b.role != DT_BODY_HAND) continue;
    link_of[i] = static_cast<int>(chain_->links.size());
    chain_->links.push_back({b.parent < 0 ? -1 : link_of[static_cast<std::size_t>(b.parent)], b.pose.position,
                             b.pose.rotation.toRotationMatrix(), b.joint.type, b.joint.axis, b.joint.dof_index});
  }
  for (const ManoPoint& m : hand.mano) {
    const LinkFrame& f = scene.link(m.link);
    chain_->points.push_back({link_of.at(static_cast<std::size_t>(f.body)), f.in_body * m.offset, m.keypoint, m.weight});
    chain_->keypoints.push_back(m.keypoint);
    if (m.keypoint == 0) chain_->wrist_keypoint = 0;
  }
  chain_->lower = scene.dof_lower();
  chain_->upper = scene.dof_upper();
  chain_->initial = scene.hand_initial_qpos;
}

Retargeter::~Retargeter() = default;

std::size_t Retargeter::correspondences() const { return chain_->points.size(); }
const std::vector<int>& Retargeter::keypoint_indices() const { return chain_->keypoints; }

std::vector<double> Retargeter::robot_keypoints(const double* q) const {
  std::vector<double> out(3 * chain_->points.size());
  chain_->points_at(q, out.data());
  return out;
}

RetargetResult Retargeter::solve(const std::vector<double>& keypoints, const std::vector<double>& initial,
                                 const RetargetObject& object) const {
  const auto start = std::chrono::steady_clock::now();
  if (keypoints.size() % 63 != 0) throw InputError("keypoints must be frames x 21 x 3");
  const std::size_t frames = keypoints.size() / 63, M = chain_->points.size();
  RetargetResult r;
  r.qpos.resize(frames * kDofs);
  r.residuals.resize(frames * M);
  r.penetration.assign(frames, 0.0);
  std::vector<double> q = initial.empty() ? chain_->initial : initial;
  if (q.size() != kDofs) throw Error("retarget: the initial guess needs 22 values");
  Frame frame;
  frame.target.resize(3 * M);
  frame.previous = q;
  const bool penetration = object.sdf && options_.penetration > 0;
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HandCost, ceres::DYNAMIC, kDofs>(
                               new HandCost{chain_.get(), &frame, penetration ? object.sdf : nullptr,
                                            std::sqrt(options_.penetration), options_.clearance},
                               static_cast<int>(penetration ? 4 * M : 3 * M)),
                           nullptr, q.data());
  if (options_.smoothness > 0)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SmoothnessCost, kDofs, kDofs>(new SmoothnessCost{&frame}),
                             nullptr, q.data());
  for (int d = 0; d < kDofs; ++d) {
    problem.SetParameterLowerBound(q.data(), d, chain_->lower[static_cast<std::size_t>(d)]);
    problem.SetParameterUpperBound(q.data(), d, chain_->upper[static_cast<std::size_t>(d)]);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.max_num_iterations = options_.max_iterations;
  options.logging_type = ceres::SILENT;
  options.num_threads = 1;
  // The first frame picks the basin every later frame stays in: solve it tightly. Later frames
  // start next to their optimum; a relative cost change of 1e-4 there is far below a millimetre.
  ceres::Solver::Options first = options;
  first.function_tolerance = 1e-10;
  first.max_num_iterations = 4 * options_.max_iterations;
  options.function_tolerance = 1e-4;
  for (std::size_t t = 0; t < frames; ++t) {
    const double* k = keypoints.data() + 63 * t;
    const Eigen::Vector3d wrist(k[0], k[1], k[2]);
    for (std::size_t j = 0; j < M; ++j) {
      const double* kp = k + 3 * chain_->points[j].keypoint;
      const Eigen::Vector3d scaled = wrist + options_.scale * (Eigen::Vector3d(kp[0], kp[1], kp[2]) - wrist);
      for (int c = 0; c < 3; ++c) frame.target[3 * j + static_cast<std::size_t>(c)] = scaled[c];
    }
    frame.smoothness = t > 0 ? std::sqrt(options_.smoothness) : 0.0;
    if (object.sdf) {
      const double* o = object.quaternion + 4 * t;
      frame.world_to_object = Eigen::Quaterniond(o[0], o[1], o[2], o[3]).normalized().conjugate().toRotationMatrix();
      frame.object_position = Eigen::Vector3d(object.position[3 * t], object.position[3 * t + 1], object.position[3 * t + 2]);
    }
    for (std::size_t d = 0; d < kDofs; ++d) q[d] = std::clamp(q[d], chain_->lower[d], chain_->upper[d]);
    ceres::Solver::Summary summary;
    ceres::Solve(t == 0 ? first : options, &problem, &summary);
    std::copy(q.begin(), q.end(), r.qpos.begin() + static_cast<long>(t * kDofs));
    const std::vector<double> achieved = robot_keypoints(q.data());
    const std::vector<double>& target = frame.target;
    for (std::size_t j = 0; j < M; ++j)
      r.residuals[t * M + j] = (Eigen::Vector3d(achieved[3 * j], achieved[3 * j + 1], achieved[3 * j + 2]) -
                                Eigen::Vector3d(target[3 * j], target[3 * j + 1], target[3 * j + 2]))
                                   .norm();
    for (std::size_t j = 0; object.sdf && j < M; ++j) {
      const Eigen::Vector3d p(achieved[3 * j], achieved[3 * j + 1], achieved[3 * j + 2]);
      r.penetration[t] = std::max(r.penetration[t], -(*object.sdf)(Eigen::Vector3d(frame.world_to_object * (p - frame.object_position))));
    }
    frame.previous = q;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

double robot_hand_length(const Experiment& e) {
  const Retargeter fk(e.scene, e.hand);
  const std::vector<double> p = fk.robot_keypoints(e.scene.hand_initial_qpos.data());
  Eigen::Vector3d wrist = Eigen::Vector3d::Zero(), tip = Eigen::Vector3d::Zero();
  bool has_wrist = false, has_tip = false;
  for (std::size_t j = 0; j < fk.correspondences(); ++j) {
    const Eigen::Vector3d x(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
    if (fk.keypoint_indices()[j] == 0) wrist = x, has_wrist = true;
    if (fk.keypoint_indices()[j] == 12) tip = x, has_tip = true;
  }
  return has_wrist && has_tip ? (tip - wrist).norm() : 0.0;
}

double human_middle_finger_length(const Reference& h) {
  if (h.mano.size() < 63) return 0;
  const auto at = [&](int k) {
    const double* p = h.mano.data() + 3 * k;
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };
  return (at(9) - at(0)).norm() + (at(10) - at(9)).norm() + (at(11) - at(10)).norm() + (at(12) - at(11)).norm();
}

ReferenceSet retarget_references(const Experiment& e, const ReferenceSet& human, const RetargetOptions& options,
                                 std::vector<RetargetReport>* reports) {
  if (human.hand != kHumanHand)
    throw InputError("retarget: the input holds references for '" + human.hand + "', not human (" + kHumanHand + ") ones");
  ReferenceSet out;
  out.hand = e.hand.plugin_name;
  out.dof_names = dof_names(e.hand);
  out.objects = human.objects;
  const double robot_length = robot_hand_length(e);
  for (const Reference& h : human.sequences) {
    RetargetOptions o = options;
    if (o.scale == 0) {
      const double human_length = human_middle_finger_length(h);
      if (!(robot_length > 0) || !(human_length > 0))
        throw InputError("retarget: scale 0 (auto) needs the middle finger of the human ('" + h.name +
                         "') and robot hands (keypoints 0 and 12); give retarget.scale");
      o.scale = robot_length / human_length;
    }
    const Retargeter retargeter(e.scene, e.hand, o);
    // The first frame starts from the experiment's initial hand, moved onto the wrist keypoint.
    std::vector<double> start = e.scene.hand_initial_qpos;
    for (int k = 0; k < 3; ++k) start[static_cast<std::size_t>(k)] = h.mano[static_cast<std::size_t>(k)];
    const ObjectSdf sdf(human.object(h.object_id));
    const RetargetResult r =
        retargeter.solve(h.mano, start, RetargetObject{&sdf, h.object_pos.data(), h.object_quat.data()});
    Reference robot = h;
    robot.dofs = e.scene.dof_count();
    robot.hand_qpos = r.qpos;
    out.sequences.push_back(std::move(robot));
    if (reports) {
      RetargetReport rep;
      rep.sequence = h.name;
      rep.frames = h.frames();
      rep.seconds = r.seconds;
      rep.scale = o.scale;
      rep.max_penetration = *std::max_element(r.penetration.begin(), r.penetration.end());
      rep.residuals = r.residuals;
      rep.penetration = r.penetration;
      const std::size_t M = retargeter.correspondences();
      for (std::size_t j = 0; j < M; ++j) {
        std::vector<double> v;
        for (std::size_t t = 0; t < rep.frames; ++t) v.push_back(r.residuals[t * M + j]);
        std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
        rep.median_residual.emplace_back(retargeter.keypoint_indices()[j], v[v.size() / 2]);
      }
      reports->push_back(std::move(rep));
    }
  }
  return out;
}

}  // namespace dt
