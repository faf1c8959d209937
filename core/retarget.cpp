#include "core/retarget.hpp"

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "core/scene_builder.hpp"

#include <algorithm>

namespace dt {
namespace {

constexpr int kDofs = 22;  // 6 wrist + 16 finger joints: both our hands (Ceres wants it fixed)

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

struct KeypointCost {
  const Retargeter::Chain* chain;
  const double* target;  // correspondences x 3, already scaled
  template <class T>
  bool operator()(const T* q, T* residual) const {
    chain->points_at(q, residual);
    for (std::size_t j = 0; j < chain->points.size(); ++j) {
      const double w = std::sqrt(chain->points[j].weight);
      for (std::size_t k = 0; k < 3; ++k) residual[3 * j + k] = w * (residual[3 * j + k] - target[3 * j + k]);
    }
    return true;
  }
};

struct SmoothnessCost {
  const double* previous;
  double weight;
  template <class T>
  bool operator()(const T* q, T* residual) const {
    for (int d = 0; d < kDofs; ++d) residual[d] = weight * (q[d] - previous[d]);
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

RetargetResult Retargeter::solve(const std::vector<double>& keypoints, const std::vector<double>& initial) const {
  const auto start = std::chrono::steady_clock::now();
  if (keypoints.size() % 63 != 0) throw InputError("keypoints must be frames x 21 x 3");
  const std::size_t frames = keypoints.size() / 63, M = chain_->points.size();
  RetargetResult r;
  r.qpos.resize(frames * kDofs);
  r.residuals.resize(frames * M);
  std::vector<double> q = initial.empty() ? chain_->initial : initial;
  if (q.size() != kDofs) throw Error("retarget: the initial guess needs 22 values");
  std::vector<double> previous = q, target(3 * M);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = options_.max_iterations;
  options.logging_type = ceres::SILENT;
  options.num_threads = 1;
  for (std::size_t t = 0; t < frames; ++t) {
    const double* k = keypoints.data() + 63 * t;
    const Eigen::Vector3d wrist(k[0], k[1], k[2]);
    for (std::size_t j = 0; j < M; ++j) {
      const double* kp = k + 3 * chain_->points[j].keypoint;
      const Eigen::Vector3d scaled = wrist + options_.scale * (Eigen::Vector3d(kp[0], kp[1], kp[2]) - wrist);
      for (int c = 0; c < 3; ++c) target[3 * j + static_cast<std::size_t>(c)] = scaled[c];
    }
    ceres::Problem problem;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<KeypointCost, ceres::DYNAMIC, kDofs>(
                                 new KeypointCost{chain_.get(), target.data()}, static_cast<int>(3 * M)),
                             nullptr, q.data());
    if (t > 0 && options_.smoothness > 0)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SmoothnessCost, kDofs, kDofs>(
                                   new SmoothnessCost{previous.data(), std::sqrt(options_.smoothness)}),
                               nullptr, q.data());
    for (int d = 0; d < kDofs; ++d) {
      q[static_cast<std::size_t>(d)] = std::clamp(q[static_cast<std::size_t>(d)], chain_->lower[static_cast<std::size_t>(d)],
                                                   chain_->upper[static_cast<std::size_t>(d)]);
      problem.SetParameterLowerBound(q.data(), d, chain_->lower[static_cast<std::size_t>(d)]);
      problem.SetParameterUpperBound(q.data(), d, chain_->upper[static_cast<std::size_t>(d)]);
    }
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    std::copy(q.begin(), q.end(), r.qpos.begin() + static_cast<long>(t * kDofs));
    const std::vector<double> achieved = robot_keypoints(q.data());
    for (std::size_t j = 0; j < M; ++j)
      r.residuals[t * M + j] = (Eigen::Vector3d(achieved[3 * j], achieved[3 * j + 1], achieved[3 * j + 2]) -
                                Eigen::Vector3d(target[3 * j], target[3 * j + 1], target[3 * j + 2]))
                                   .norm();
    previous = q;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

ReferenceSet retarget_references(const Experiment& e, const ReferenceSet& human, const RetargetOptions& options,
                                 std::vector<RetargetReport>* reports) {
  if (human.hand != kHumanHand)
    throw InputError("retarget: the input holds references for '" + human.hand + "', not human (" + kHumanHand + ") ones");
  const Retargeter retargeter(e.scene, e.hand, options);
  ReferenceSet out;
  out.hand = e.hand.plugin_name;
  out.dof_names = dof_names(e.hand);
  out.objects = human.objects;
  for (const Reference& h : human.sequences) {
    // The first frame starts from the experiment's initial hand, moved onto the wrist keypoint.
    std::vector<double> start = e.scene.hand_initial_qpos;
    for (int k = 0; k < 3; ++k) start[static_cast<std::size_t>(k)] = h.mano[static_cast<std::size_t>(k)];
    const RetargetResult r = retargeter.solve(h.mano, start);
    Reference robot = h;
    robot.dofs = e.scene.dof_count();
    robot.hand_qpos = r.qpos;
    out.sequences.push_back(std::move(robot));
    if (reports) {
      RetargetReport rep;
      rep.sequence = h.name;
      rep.frames = h.frames();
      rep.seconds = r.seconds;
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
