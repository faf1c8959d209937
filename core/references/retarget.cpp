#include "core/references/retarget.hpp"

#include <ceres/ceres.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iterator>
#include <mutex>
#include <sstream>

#include "core/common/error.hpp"
#include "core/common/progress.hpp"
#include "core/common/pose.hpp"
#include "core/scene/scene_builder.hpp"

namespace dt {
namespace {

constexpr int kDofs = 22;  // 6 wrist + 16 finger joints: both our hands (Ceres wants it fixed)
constexpr std::size_t kMaxPoints = 32;  // keypoint links (MANO has 21 keypoints)

template <class T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <class T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

double scalar(double v) { return v; }
template <class T, int N>
double scalar(const ceres::Jet<T, N>& v) { return v.a; }

// A unit quaternion (w, x, y, z) as a rotation matrix, for doubles and Jets.
template <class T>
Mat3<T> rotation_matrix(const T* q) {
  const T w = q[0], x = q[1], y = q[2], z = q[3];
  Mat3<T> R;
  R << T(1) - T(2) * (y * y + z * z), T(2) * (x * y - w * z), T(2) * (x * z + w * y),  //
      T(2) * (x * y + w * z), T(1) - T(2) * (x * x + z * z), T(2) * (y * z - w * x),  //
      T(2) * (x * z - w * y), T(2) * (y * z + w * x), T(1) - T(2) * (x * x + y * y);
  return R;
}

// Wrist angles (R = Rx(a) Ry(b) Rz(c)) for a rotation, nearest the previous frame's: of the two
// Euler solutions, the one closer to `previous`, each angle unwrapped next to it. Through gimbal
// lock the chain then turns the short way instead of flipping.
Eigen::Vector3d continuous_wrist_euler(const Eigen::Quaterniond& q, const Eigen::Vector3d& previous) {
  const Eigen::Vector3d e = wrist_euler_from_quat(q, previous);
  Eigen::Vector3d other(e[0] + M_PI, M_PI - e[1], e[2] + M_PI);
  for (int k = 0; k < 3; ++k) other[k] = previous[k] + std::remainder(other[k] - previous[k], 2.0 * M_PI);
  return (other - previous).squaredNorm() < (e - previous).squaredNorm() ? other : e;
}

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
    std::vector<std::size_t> spheres;  // its link's collision spheres: what touches for it (contact term)
  };
  // The hand's collision geometry as spheres (centre in the link's body frame): what the
  // penetration term keeps out of the object, all of the hand and not only its keypoint links.
  struct Sphere {
    int link;
    Eigen::Vector3d centre;
    double radius;
  };
  std::vector<Link> links;
  std::vector<Point> points;
  std::vector<Sphere> spheres;
  std::vector<int> keypoints;
  std::vector<double> lower, upper, initial;
  bool table = false;  // the scene's table top, which the hand stays above: its height and extent
  double table_top = 0, table_half_x = 0, table_half_y = 0;

  // Keypoint link positions (points.size() x 3) into `out` and, when `centres` is given, the
  // spheres' centres (spheres.size() x 3): one forward kinematics for both. With `wrist` (a unit
  // quaternion w, x, y, z), the palm's rotation is that quaternion and q[3..5] are not read: the
  // solver's singularity-free wrist (the Euler chain locks where the palm's z axis meets world x).
  template <class T>
  void points_at(const T* q, T* out, T* centres = nullptr, const T* wrist = nullptr, const char* only = nullptr) const {
    std::vector<Mat3<T>> R(links.size());
    std::vector<Vec3<T>> p(links.size());
    for (std::size_t i = 0; i < links.size(); ++i) {
      const Link& l = links[i];
      Mat3<T> local = l.rot.cast<T>();
      Vec3<T> origin = l.pos.cast<T>();
      if (wrist && l.type == DT_JOINT_REVOLUTE && l.dof >= 3 && l.dof < 6) {
        if (l.dof == 3) local = local * rotation_matrix(wrist);
      } else if (l.type == DT_JOINT_REVOLUTE) {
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
    for (std::size_t j = 0; centres && j < spheres.size(); ++j) {
      if (only && !only[j]) continue;
      const std::size_t l = static_cast<std::size_t>(spheres[j].link);
      const Vec3<T> w = p[l] + R[l] * spheres[j].centre.cast<T>();
      for (int k = 0; k < 3; ++k) centres[3 * j + static_cast<std::size_t>(k)] = w[k];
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
  double previous_wrist[4] = {1, 0, 0, 0};
  double clearance = 0;  // m the hand's geometry keeps from the object this frame
  // Per keypoint link: the gap its human keypoint's digit keeps from the object (m), where it
  // touches it; -1 where it does not.
  std::vector<double> contact_gap;
  bool touching = false;  // some keypoint link has a gap to keep
  // Spheres within reach of the object or the table at the frame's warm start; the others cannot
  // touch either within one frame's motion and get no residual (most of the hand, most frames):
  // the problem then has rows only for the spheres that can touch.
  std::vector<char> near;  // placed at all (in table_spheres or object_spheres)
  std::vector<std::size_t> table_spheres, object_spheres;  // which residuals each sphere gets
};
constexpr double kNear = 0.015;  // m: more than a hand moves in a frame (0.9 m/s at 60 fps)
// The shadow solution is taken where it fits the keypoints better by this much (weighted m^2:
// 2 mm on one keypoint).
constexpr double kShadowGain = 4e-6;
constexpr double kSameSolution = 1e-3;  // rad or m (and quaternion components): no jump at all

// A human keypoint this close to the object's surface is a digit touching it (a phalanx's radius).
constexpr double kHumanDigitRadius = 0.009;
// A human digit this close to the surface (beyond its radius) touches it, for the contact term.
constexpr double kContactMargin = 0.005;

// The keypoint term and, with an object, the penetration term (one residual per hand sphere):
// one forward kinematics for both.
struct HandCost {
  const Retargeter::Chain* chain;
  const Frame* frame;
  const ObjectSdf* sdf;  // null: no penetration residuals
  double penetration;
  bool geometry;  // false: the keypoint term only (the placed spheres get no rows)
  double contact = 0;  // sqrt(nu); with geometry and sdf, M contact rows follow the keypoints'
  template <class T>
  bool operator()(const T* q, const T* wrist, T* residual) const {
    T points[3 * kMaxPoints];
    const std::size_t M = chain->points.size(), S = chain->spheres.size();
    const bool contact_rows = geometry && sdf && contact > 0;
    const bool placed = geometry && (!frame->table_spheres.empty() || !frame->object_spheres.empty() ||
                                     (contact_rows && frame->touching));
    std::vector<T> centres(placed ? 3 * S : 0);
    chain->points_at(q, points, placed ? centres.data() : nullptr, wrist, frame->near.data());
    for (std::size_t j = 0; j < M; ++j) {
      const double w = std::sqrt(chain->points[j].weight);
      for (std::size_t k = 0; k < 3; ++k) residual[3 * j + k] = w * (points[3 * j + k] - frame->target[3 * j + k]);
    }
    std::size_t next = 3 * M;
    if (contact_rows) {
      // The link's geometry nearest the object (its point where it has none) keeps the gap.
      const Mat3<T> R = frame->world_to_object.cast<T>();
      const Vec3<T> o = frame->object_position.cast<T>();
      for (std::size_t j = 0; j < M; ++j) {
        const double gap = frame->contact_gap[j];
        T r = T(0);
        if (gap >= 0) {
          T nearest = T(1e9);
          for (const std::size_t s : chain->points[j].spheres) {
            const Vec3<T> c(centres[3 * s], centres[3 * s + 1], centres[3 * s + 2]);
            const T d = (*sdf)(Vec3<T>(R * (c - o))) - T(chain->spheres[s].radius);
            if (d < nearest) nearest = d;
          }
          if (chain->points[j].spheres.empty())
            nearest = (*sdf)(Vec3<T>(R * (Vec3<T>(points[3 * j], points[3 * j + 1], points[3 * j + 2]) - o)));
          if (nearest > T(gap)) r = T(contact) * (nearest - T(gap));
        }
        residual[next++] = r;
      }
    }
    if (!placed) return true;
    for (const std::size_t j : frame->table_spheres) {
      const T depth = T(chain->spheres[j].radius + chain->table_top) - centres[3 * j + 2];
      const bool over = std::abs(scalar(centres[3 * j])) < chain->table_half_x && std::abs(scalar(centres[3 * j + 1])) < chain->table_half_y;
      residual[next++] = over && depth > T(0) ? T(penetration) * depth : T(0);
    }
    if (!sdf) return true;
    const Mat3<T> R = frame->world_to_object.cast<T>();
    const Vec3<T> o = frame->object_position.cast<T>();
    for (const std::size_t j : frame->object_spheres) {
      const Vec3<T> c(centres[3 * j], centres[3 * j + 1], centres[3 * j + 2]);
      const T depth = T(frame->clearance + chain->spheres[j].radius) - (*sdf)(Vec3<T>(R * (c - o)));
      residual[next++] = depth > T(0) ? T(penetration) * depth : T(0);
    }
    return true;
  }
};

// lambda |q - q_previous|^2 over the translations and fingers, and the wrist's rotation from the
// previous frame's (twice the vector part of previous^-1 * wrist: its angle for small turns).
struct SmoothnessCost {
  const Frame* frame;
  template <class T>
  bool operator()(const T* q, const T* wrist, T* residual) const {
    for (int d = 0; d < kDofs; ++d)
      residual[d] = d >= 3 && d < 6 ? T(0) : frame->smoothness * (q[d] - frame->previous[static_cast<std::size_t>(d)]);
    const double* p = frame->previous_wrist;
    const T x = p[0] * wrist[1] - p[1] * wrist[0] - p[2] * wrist[3] + p[3] * wrist[2];
    const T y = p[0] * wrist[2] + p[1] * wrist[3] - p[2] * wrist[0] - p[3] * wrist[1];
    const T z = p[0] * wrist[3] - p[1] * wrist[2] + p[2] * wrist[1] - p[3] * wrist[0];
    residual[3] = T(2 * frame->smoothness) * x;
    residual[4] = T(2 * frame->smoothness) * y;
    residual[5] = T(2 * frame->smoothness) * z;
    return true;
  }
};

// A collision geom as spheres that cover it (centres in the geom's frame): a sphere is itself; a
// capsule or cylinder spheres of its radius along its axis (a cylinder's rims as points); a box
// spheres of its smallest half extent on a grid over the other two, and its corners as points; a
// convex mesh its vertices. Spacing about a radius (coarser on large thin boxes), so the gaps
// between neighbours stay shallow against millimetre clearances.
std::vector<std::pair<Eigen::Vector3d, double>> geom_spheres(const Geom& g) {
  std::vector<std::pair<Eigen::Vector3d, double>> out;
  const auto along = [](double half, double radius, int most) {  // sphere centres covering [-half, half]
    const double reach = std::max(0.0, half - radius);
    const int n = std::min(most, static_cast<int>(std::ceil(reach / std::max(radius, 1e-3))) + 1);
    std::vector<double> c;
    for (int i = 0; i < n; ++i) c.push_back(n == 1 ? 0.0 : -reach + 2 * reach * i / (n - 1));
    return c;
  };
  switch (g.type) {
    case DT_GEOM_SPHERE:
      out.emplace_back(Eigen::Vector3d::Zero(), g.size[0]);
      break;
    case DT_GEOM_CAPSULE:
    case DT_GEOM_CYLINDER: {
      const double half = g.size[1] + (g.type == DT_GEOM_CAPSULE ? g.size[0] : 0.0);
      for (double z : along(half, g.size[0], 8)) out.emplace_back(Eigen::Vector3d(0, 0, z), g.size[0]);
      for (int i = 0; g.type == DT_GEOM_CYLINDER && i < 6; ++i)  // the rims the end spheres round off
        for (const double z : {-half, half})
          out.emplace_back(Eigen::Vector3d(g.size[0] * std::cos(i * M_PI / 3), g.size[0] * std::sin(i * M_PI / 3), z), 0.0);
      break;
    }
    case DT_GEOM_BOX: {
      int thin = 0;
      for (int k = 1; k < 3; ++k)
        if (g.size[k] < g.size[thin]) thin = k;
      const int a = (thin + 1) % 3, b = (thin + 2) % 3;
      const double r = g.size[thin];
      // At most 4 x 4: a thin plate's spheres are small, and a finer grid costs more than the
      // shallow gaps between them (at most its thickness deep) are worth.
      for (double u : along(g.size[a], r, 4))
        for (double v : along(g.size[b], r, 4)) {
          Eigen::Vector3d c = Eigen::Vector3d::Zero();
          c[a] = u;
          c[b] = v;
          out.emplace_back(c, r);
        }
      for (int i = 0; i < 8; ++i)  // the corners the spheres round off
        out.emplace_back(Eigen::Vector3d((i & 1 ? 1 : -1) * g.size[0], (i & 2 ? 1 : -1) * g.size[1], (i & 4 ? 1 : -1) * g.size[2]), 0.0);
      break;
    }
    case DT_GEOM_CONVEX_MESH: {
      const std::size_t n = g.mesh_vertices.size() / 3, step = std::max<std::size_t>(1, n / 32);
      for (std::size_t i = 0; i < n; i += step)
        out.emplace_back(Eigen::Vector3d(g.mesh_vertices[3 * i], g.mesh_vertices[3 * i + 1], g.mesh_vertices[3 * i + 2]), 0.0);
      break;
    }
    default:
      break;
  }
  return out;
}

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
    chain_->points.push_back({link_of.at(static_cast<std::size_t>(f.body)), f.in_body * m.offset, m.keypoint, m.weight, {}});
    chain_->keypoints.push_back(m.keypoint);
  }
  for (const Body& b : scene.bodies)
    for (const Geom& g : b.geoms)
      if (b.name == "table" && g.collision_group == DT_COLLISION_TABLE && g.type == DT_GEOM_BOX) {
        chain_->table = true;
        chain_->table_top = b.pose.position.z() + g.pose.position.z() + g.size.z();
        chain_->table_half_x = g.size.x();
        chain_->table_half_y = g.size.y();
      }
  for (std::size_t i = 0; i < scene.bodies.size(); ++i)
    for (const Geom& g : scene.bodies[i].geoms)
      if (link_of[i] >= 0 && g.collision_group == DT_COLLISION_HAND)
        for (const auto& [centre, radius] : geom_spheres(g))
          chain_->spheres.push_back({link_of[i], g.pose.position + g.pose.rotation * centre, radius});
  for (Chain::Point& point : chain_->points)
    for (std::size_t j = 0; j < chain_->spheres.size(); ++j)
      if (chain_->spheres[j].link == point.link) point.spheres.push_back(j);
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

double Retargeter::surface_gap(const double* q, const ObjectSdf& sdf, const Eigen::Matrix3d& world_to_object,
                               const Eigen::Vector3d& object_position) const {
  std::vector<double> points(3 * chain_->points.size()), centres(3 * chain_->spheres.size());
  chain_->points_at(q, points.data(), centres.data());
  double gap = 1e9;
  for (std::size_t j = 0; j < chain_->spheres.size(); ++j) {
    const Eigen::Vector3d c(centres[3 * j], centres[3 * j + 1], centres[3 * j + 2]);
    gap = std::min(gap, sdf(Eigen::Vector3d(world_to_object * (c - object_position))) - chain_->spheres[j].radius);
  }
  return gap;
}

double Retargeter::deepest_penetration(const double* q, const ObjectSdf& sdf, const Eigen::Matrix3d& world_to_object,
                                       const Eigen::Vector3d& object_position) const {
  return std::max(0.0, -surface_gap(q, sdf, world_to_object, object_position));
}

namespace {

// The squeeze's least squares: each touching finger sphere `squeeze` inside the object (one
// residual each, two-sided), and every finger joint drawn to the reference's angle (kHold per
// radian: a radian costs what a centimetre of squeeze does). The wrist is held by the manifold.
struct SqueezeCost {
  const Retargeter::Chain* chain;
  const ObjectSdf* sdf;
  const std::vector<std::size_t>* touching;
  const std::vector<char>* only;  // the touching spheres, for points_at
  const double* reference;        // the frame's qpos
  Eigen::Matrix3d world_to_object;
  Eigen::Vector3d object_position;
  double squeeze;
  static constexpr double kHold = 0.01;
  template <class T>
  bool operator()(const T* q, T* residual) const {
    T points[3 * kMaxPoints];
    std::vector<T> centres(3 * chain->spheres.size());
    chain->points_at(q, points, centres.data(), static_cast<const T*>(nullptr), only->data());
    const Mat3<T> R = world_to_object.cast<T>();
    const Vec3<T> o = object_position.cast<T>();
    std::size_t next = 0;
    for (const std::size_t j : *touching) {
      const Vec3<T> c(centres[3 * j], centres[3 * j + 1], centres[3 * j + 2]);
      residual[next++] = (*sdf)(Vec3<T>(R * (c - o))) - T(chain->spheres[j].radius) + T(squeeze);
    }
    for (int d = 6; d < kDofs; ++d) residual[next++] = T(kHold) * (q[d] - T(reference[d]));
    return true;
  }
};

}  // namespace

std::vector<double> Retargeter::squeeze_targets(const std::vector<double>& qpos, const RetargetObject& object,
                                                double squeeze, double touch) const {
  if (qpos.size() % kDofs != 0) throw Error("squeeze_targets: qpos must be frames x 22");
  std::vector<double> out = qpos;
  if (!object.sdf || squeeze <= 0) return out;
  const std::size_t frames = qpos.size() / kDofs, S = chain_->spheres.size();
  // The spheres a finger joint moves (links come parent first): the palm's cannot squeeze.
  std::vector<char> moved(chain_->links.size(), 0);
  for (std::size_t i = 0; i < chain_->links.size(); ++i) {
    const Chain::Link& l = chain_->links[i];
    moved[i] = (l.type == DT_JOINT_REVOLUTE || l.type == DT_JOINT_PRISMATIC) && l.dof >= 6;
    if (l.parent >= 0 && moved[static_cast<std::size_t>(l.parent)]) moved[i] = 1;
  }
  std::vector<double> points(3 * chain_->points.size()), centres(3 * S);
  std::vector<std::size_t> touching;
  std::vector<char> only(S, 0);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 30;
  options.logging_type = ceres::SILENT;
  options.num_threads = 1;
  for (std::size_t t = 0; t < frames; ++t) {
    const double* q = qpos.data() + t * kDofs;
    const Eigen::Matrix3d world_to_object = object.world_to_object(t);
    const Eigen::Vector3d object_position = object.position_at(t);
    chain_->points_at(q, points.data(), centres.data());
    touching.clear();
    std::fill(only.begin(), only.end(), 0);
    for (std::size_t j = 0; j < S; ++j) {
      if (!moved[static_cast<std::size_t>(chain_->spheres[j].link)]) continue;
      const Eigen::Vector3d c(centres[3 * j], centres[3 * j + 1], centres[3 * j + 2]);
      if ((*object.sdf)(Eigen::Vector3d(world_to_object * (c - object_position))) - chain_->spheres[j].radius < touch) {
        touching.push_back(j);
        only[j] = 1;
      }
    }
    if (touching.empty()) continue;
    double* x = out.data() + t * kDofs;
    ceres::Problem problem;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<SqueezeCost, ceres::DYNAMIC, kDofs>(
            new SqueezeCost{chain_.get(), object.sdf, &touching, &only, q, world_to_object, object_position, squeeze},
            static_cast<int>(touching.size() + kDofs - 6)),
        nullptr, x);
    problem.SetManifold(x, new ceres::SubsetManifold(kDofs, {0, 1, 2, 3, 4, 5}));
    for (int d = 6; d < kDofs; ++d) {
      problem.SetParameterLowerBound(x, d, chain_->lower[static_cast<std::size_t>(d)]);
      problem.SetParameterUpperBound(x, d, chain_->upper[static_cast<std::size_t>(d)]);
    }
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
  }
  return out;
}

std::size_t Retargeter::hand_spheres() const { return chain_->spheres.size(); }

void Retargeter::align_wrist(const double* frame_keypoints, std::vector<double>& q) const {
  // Robot keypoint links with the wrist at the world's origin and unrotated (palm frame = world):
  // then the palm's pose is the rigid motion that carries them onto the scaled human keypoints.
  std::vector<double> at_origin = q;
  std::fill(at_origin.begin(), at_origin.begin() + 6, 0.0);
  const std::vector<double> robot = robot_keypoints(at_origin.data());
  const Eigen::Vector3d wrist(frame_keypoints[0], frame_keypoints[1], frame_keypoints[2]);
  const std::size_t M = chain_->points.size();
  Eigen::Vector3d robot_mean = Eigen::Vector3d::Zero(), human_mean = Eigen::Vector3d::Zero();
  double total = 0;
  std::vector<Eigen::Vector3d> P(M), X(M);
  for (std::size_t j = 0; j < M; ++j) {
    const double* k = frame_keypoints + 3 * chain_->points[j].keypoint;
    P[j] = Eigen::Vector3d(robot[3 * j], robot[3 * j + 1], robot[3 * j + 2]);
    X[j] = wrist + options_.scale * (Eigen::Vector3d(k[0], k[1], k[2]) - wrist);
    const double w = chain_->points[j].weight;
    robot_mean += w * P[j], human_mean += w * X[j], total += w;
  }
  if (!(total > 0)) return;
  robot_mean /= total, human_mean /= total;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t j = 0; j < M; ++j) H += chain_->points[j].weight * (P[j] - robot_mean) * (X[j] - human_mean).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
  flip(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = svd.matrixV() * flip * svd.matrixU().transpose();
  const Eigen::Vector3d t = human_mean - R * robot_mean;
  const Eigen::Vector3d euler = wrist_euler_from_quat(Eigen::Quaterniond(R), Eigen::Vector3d::Zero());
  for (int k = 0; k < 3; ++k) {
    q[static_cast<std::size_t>(k)] = t[k];
    q[static_cast<std::size_t>(3 + k)] = euler[k];
  }
}

namespace {

// One sequence's frame-by-frame fit: the frame being fitted (targets, object pose, clearance), the
// spheres placed within reach of the table or the object, and the Ceres problem of a solve.
class SequenceFit {
 public:
  SequenceFit(const Retargeter::Chain& chain, const RetargetOptions& options, const RetargetObject& object,
              RetargetResult& result)
      : chain_(chain),
        options_(options),
        object_(object),
        result_(result),
        penetration_(object.sdf && options.penetration > 0),
        table_(chain.table && options.penetration > 0),
        points_(3 * chain.points.size()),
        centres_(3 * chain.spheres.size()) {
    frame.target.resize(3 * chain.points.size());
    frame.contact_gap.assign(chain.points.size(), -1.0);
    frame.near.assign(chain.spheres.size(), 1);
    later_.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    later_.max_num_iterations = options.max_iterations;
    later_.logging_type = ceres::SILENT;
    later_.num_threads = 1;
    // The first frame picks the basin every later frame stays in: solve it tightly. Later frames
    // start next to their optimum; a relative cost change of 1e-4 there is far below a millimetre.
    first_ = later_;
    first_.function_tolerance = 1e-10;
    first_.max_num_iterations = 4 * options.max_iterations;
    later_.function_tolerance = 1e-4;
  }

  Frame frame;

  bool geometry() const { return penetration_ || table_; }

  // Frame t's targets (the keypoints k, 21 x 3, scaled about the wrist), smoothness, object pose
  // and clearance.
  void set_frame(const double* k, std::size_t t) {
    const Eigen::Vector3d wrist_keypoint(k[0], k[1], k[2]);
    for (std::size_t j = 0; j < chain_.points.size(); ++j) {
      const double* kp = k + 3 * chain_.points[j].keypoint;
      const Eigen::Vector3d scaled = wrist_keypoint + options_.scale * (Eigen::Vector3d(kp[0], kp[1], kp[2]) - wrist_keypoint);
      for (int c = 0; c < 3; ++c) frame.target[3 * j + static_cast<std::size_t>(c)] = scaled[c];
    }
    frame.smoothness = t > 0 ? std::sqrt(options_.smoothness) : 0.0;
    if (!object_.sdf) return;
    frame.world_to_object = object_.world_to_object(t);
    frame.object_position = object_.position_at(t);
    // Where the human hand is clear of the object, the robot's keeps (up to approach_clearance)
    // the human's own gap: a tracking error on the approach then does not push the object.
    double gap = 1e9;
    for (int j = 0; j < 21; ++j) {
      const Eigen::Vector3d p(k[3 * j], k[3 * j + 1], k[3 * j + 2]);
      gap = std::min(gap, (*object_.sdf)(Eigen::Vector3d(frame.world_to_object * (p - frame.object_position))));
    }
    frame.clearance = options_.clearance + std::clamp(gap - kHumanDigitRadius, 0.0, options_.approach_clearance);
    frame.touching = false;
    for (std::size_t j = 0; j < chain_.points.size(); ++j) {
      const double* kp = k + 3 * chain_.points[j].keypoint;  // unscaled: where the human digit really is
      const double g = (*object_.sdf)(Eigen::Vector3d(frame.world_to_object * (Eigen::Vector3d(kp[0], kp[1], kp[2]) - frame.object_position))) -
                       kHumanDigitRadius;
      frame.contact_gap[j] = contacts() && g < kContactMargin ? std::max(g, 0.0) : -1.0;
      if (frame.contact_gap[j] >= 0) frame.touching = true;
    }
  }

  bool contacts() const { return penetration_ && options_.contact > 0; }

  // The spheres that get rows, from where the hand is at (q, wrist): those within reach of the
  // table or the object this frame; every one when `all` (the first frame may start anywhere).
  void place(const double* q, const double* wrist, bool all) {
    frame.table_spheres.clear();
    frame.object_spheres.clear();
    if (!geometry()) return;
    if (!all) chain_.points_at(q, points_.data(), centres_.data(), wrist);
    for (std::size_t j = 0; j < chain_.spheres.size(); ++j) {
      const Eigen::Vector3d c(centres_[3 * j], centres_[3 * j + 1], centres_[3 * j + 2]);
      const double reach = chain_.spheres[j].radius + kNear;
      if (table_ && (all || c.z() - chain_.table_top < reach)) frame.table_spheres.push_back(j);
      if (penetration_ && (all || (*object_.sdf)(Eigen::Vector3d(frame.world_to_object * (c - frame.object_position))) <
                                      reach + frame.clearance))
        frame.object_spheres.push_back(j);
    }
    std::fill(frame.near.begin(), frame.near.end(), 0);
    for (const std::size_t j : frame.table_spheres) frame.near[j] = 1;
    for (const std::size_t j : frame.object_spheres) frame.near[j] = 1;
    for (std::size_t j = 0; j < chain_.points.size(); ++j)  // the contact term's links
      if (frame.contact_gap[j] >= 0)
        for (const std::size_t s : chain_.points[j].spheres) frame.near[s] = 1;
  }

  // A problem per solve, with rows for the placed spheres only (none without `with_geometry`):
  // most of a hand's spheres are far from everything in most frames, and zero rows still cost
  // (J^T J).
  void solve(bool first_frame, bool with_geometry, std::vector<double>& q, double* wrist) {
    const std::size_t M = chain_.points.size();
    const std::size_t rows =
        with_geometry ? frame.table_spheres.size() + frame.object_spheres.size() + (contacts() ? M : 0) : 0;
    ceres::Problem problem;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HandCost, ceres::DYNAMIC, kDofs, 4>(
                                 new HandCost{&chain_, &frame, penetration_ ? object_.sdf : nullptr,
                                              std::sqrt(options_.penetration), with_geometry, contact_weight()},
                                 static_cast<int>(3 * M + rows)),
                             nullptr, q.data(), wrist);
    if (options_.smoothness > 0)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SmoothnessCost, kDofs, kDofs, 4>(new SmoothnessCost{&frame}),
                               nullptr, q.data(), wrist);
    problem.SetManifold(q.data(), new ceres::SubsetManifold(kDofs, {3, 4, 5}));
    problem.SetManifold(wrist, new ceres::QuaternionManifold);
    for (int d = 0; d < kDofs; ++d) {
      if (d >= 3 && d < 6) continue;
      problem.SetParameterLowerBound(q.data(), d, chain_.lower[static_cast<std::size_t>(d)]);
      problem.SetParameterUpperBound(q.data(), d, chain_.upper[static_cast<std::size_t>(d)]);
    }
    ceres::Solver::Summary summary;
    ceres::Solve(first_frame ? first_ : later_, &problem, &summary);
    result_.iterations += summary.iterations.size();
    result_.evaluations += static_cast<std::size_t>(summary.num_residual_evaluations + summary.num_jacobian_evaluations);
  }

  // The weighted keypoint term at (q, wrist).
  double contact_weight() const { return contacts() ? std::sqrt(options_.contact) : 0.0; }

  double keypoint_cost(const double* q, const double* wrist) {
    residual_.resize(frame.target.size());
    HandCost{&chain_, &frame, nullptr, 0.0, false}(q, wrist, residual_.data());
    double sum = 0;
    for (const double v : residual_) sum += v * v;
    return sum;
  }

  // Whether every sphere at (q, wrist) keeps its clearance from the object and the table, and
  // every touching keypoint link its human's gap (the shadow, without the geometry, lets go).
  bool clear(const double* q, const double* wrist) {
    place(q, wrist, false);
    residual_.resize(frame.target.size() + frame.table_spheres.size() + frame.object_spheres.size() +
                     (contacts() ? chain_.points.size() : 0));
    HandCost{&chain_, &frame, penetration_ ? object_.sdf : nullptr, 1.0, true, contact_weight()}(q, wrist, residual_.data());
    return std::all_of(residual_.begin() + static_cast<long>(frame.target.size()), residual_.end(),
                       [](double v) { return v == 0; });
  }

 private:
  const Retargeter::Chain& chain_;
  const RetargetOptions& options_;
  const RetargetObject& object_;
  RetargetResult& result_;
  const bool penetration_, table_;
  ceres::Solver::Options first_, later_;
  std::vector<double> points_, centres_, residual_;
};

}  // namespace

RetargetResult Retargeter::solve(const std::vector<double>& keypoints, const std::vector<double>& initial,
                                 const RetargetObject& object) const {
  const auto start = std::chrono::steady_clock::now();
  if (keypoints.size() % 63 != 0) throw InputError("keypoints must be frames x 21 x 3");
  const std::size_t frames = keypoints.size() / 63, M = chain_->points.size();
  RetargetResult r;
  r.qpos.resize(frames * kDofs);
  r.residuals.resize(frames * M);
  r.penetration.assign(frames, 0.0);
  r.frames_at_lower.assign(kDofs, 0);
  r.frames_at_upper.assign(kDofs, 0);
  std::vector<double> q = initial.empty() ? chain_->initial : initial;
  if (q.size() != kDofs) throw Error("retarget: the initial guess needs 22 values");
  SequenceFit fit(*chain_, options_, object, r);
  Frame& frame = fit.frame;
  frame.previous = q;
  // The solver turns the palm by a unit quaternion (no lock, no bound); q[3..5] are held and set
  // from it after each frame, unwrapped next to the previous frame's angles.
  const Eigen::Quaterniond initial_wrist = quat_from_wrist_euler(q[3], q[4], q[5]);
  double wrist[4] = {initial_wrist.w(), initial_wrist.x(), initial_wrist.y(), initial_wrist.z()};
  std::copy(wrist, wrist + 4, frame.previous_wrist);
  const bool geometry = fit.geometry();
  std::vector<double> free_q = q;  // the shadow solution, without the geometry
  double free_wrist[4];
  std::copy(wrist, wrist + 4, free_wrist);
  bool on_shadow = false;  // the hand took the shadow's solution last frame
  Eigen::Vector3d euler(q[3], q[4], q[5]);
  for (std::size_t t = 0; t < frames; ++t) {
    fit.set_frame(keypoints.data() + 63 * t, t);
    for (std::size_t d = 0; d < kDofs; ++d)
      if (d < 3 || d >= 6) q[d] = std::clamp(q[d], chain_->lower[d], chain_->upper[d]);
    // Warm starts keep a digit in the basin the geometry pushed it into (a finger held over the
    // table at the grasp stays bent on a joint limit after the lift). A shadow solution without the
    // geometry runs beside, from its own previous frame; where it is clear of the object and the
    // table (with the clearances) the hand takes it: at once while the hand is on it (then it is
    // the hand's own solution), else where it fits the keypoints better or differs by nothing.
    bool on = false;
    if (geometry) {
      std::swap(frame.previous, free_q);
      for (int c = 0; c < 4; ++c) std::swap(frame.previous_wrist[c], free_wrist[c]);
      std::vector<double> shadow = frame.previous;
      double shadow_wrist[4];
      std::copy(frame.previous_wrist, frame.previous_wrist + 4, shadow_wrist);
      fit.solve(t == 0, false, shadow, shadow_wrist);
      std::swap(frame.previous, free_q);
      for (int c = 0; c < 4; ++c) std::swap(frame.previous_wrist[c], free_wrist[c]);
      free_q = shadow;
      std::copy(shadow_wrist, shadow_wrist + 4, free_wrist);
      on = on_shadow && fit.clear(free_q.data(), free_wrist);
    }
    if (!on) {
      fit.place(q.data(), wrist, t == 0);
      fit.solve(t == 0, geometry, q, wrist);
      if (geometry) {
        double apart = 0;
        for (std::size_t d = 0; d < kDofs; ++d) apart = std::max(apart, d >= 3 && d < 6 ? 0.0 : std::abs(q[d] - free_q[d]));
        for (int c = 0; c < 4; ++c) apart = std::max(apart, std::abs(wrist[c] - free_wrist[c]));
        const double gain = fit.keypoint_cost(q.data(), wrist) - fit.keypoint_cost(free_q.data(), free_wrist);
        on = (gain > kShadowGain || apart < kSameSolution) && fit.clear(free_q.data(), free_wrist);
      }
    }
    if (on) {
      q = free_q;
      std::copy(free_wrist, free_wrist + 4, wrist);
      ++r.shadow_frames;
    }
    on_shadow = on;
    const Eigen::Quaterniond turned = Eigen::Quaterniond(wrist[0], wrist[1], wrist[2], wrist[3]).normalized();
    euler = continuous_wrist_euler(turned, t == 0 ? Eigen::Vector3d::Zero() : euler);
    for (std::size_t k3 = 0; k3 < 3; ++k3) q[3 + k3] = std::clamp(euler[static_cast<long>(k3)], chain_->lower[3 + k3], chain_->upper[3 + k3]);
    std::copy(q.begin(), q.end(), r.qpos.begin() + static_cast<long>(t * kDofs));
    const std::vector<double> achieved = robot_keypoints(q.data());
    const std::vector<double>& target = frame.target;
    for (std::size_t j = 0; j < M; ++j)
      r.residuals[t * M + j] = (Eigen::Vector3d(achieved[3 * j], achieved[3 * j + 1], achieved[3 * j + 2]) -
                                Eigen::Vector3d(target[3 * j], target[3 * j + 1], target[3 * j + 2]))
                                   .norm();
    if (object.sdf) r.penetration[t] = deepest_penetration(q.data(), *object.sdf, frame.world_to_object, frame.object_position);
    for (std::size_t d = 0; d < kDofs; ++d) {
      const double margin = 1e-4 * std::max(1.0, chain_->upper[d] - chain_->lower[d]);
      if (q[d] <= chain_->lower[d] + margin) ++r.frames_at_lower[d];
      if (q[d] >= chain_->upper[d] - margin) ++r.frames_at_upper[d];
    }
    frame.previous = q;
    std::copy(wrist, wrist + 4, frame.previous_wrist);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

RetargetOptions retarget_options(const RetargetConfig& c) {
  RetargetOptions o;
  o.smoothness = c.smoothness;
  o.scale = c.scale;
  o.penetration = c.penetration;
  o.clearance = c.clearance;
  o.approach_clearance = c.approach_clearance;
  o.contact = c.contact;
  return o;
}

double robot_hand_length(const Scene& scene, const HandDescription& hand) {
  const Retargeter fk(scene, hand);
  const std::vector<double> p = fk.robot_keypoints(scene.hand_initial_qpos.data());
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
                                 std::vector<RetargetReport>* reports, unsigned threads) {
  if (human.hand != kHumanHand)
    throw InputError("retarget: the input holds references for '" + human.hand + "', not human (" + kHumanHand + ") ones");
  ReferenceSet out;
  out.hand = e.hand.plugin_name;
  out.dof_names = dof_names(e.hand);
  out.objects = human.objects;
  const double robot_length = robot_hand_length(e.scene, e.hand);
  const std::size_t n = human.sequences.size();
  out.sequences.resize(n);
  std::vector<RetargetReport> made(reports ? n : 0);
  // Sequences are independent: one per thread, each written to its own slot (the same output
  // whatever the thread count).
  const auto retarget_one = [&](std::size_t i) {
    const Reference& h = human.sequences[i];
    RetargetOptions o = options;
    if (o.scale == 0) {
      const double human_length = human_middle_finger_length(h);
      if (!(robot_length > 0) || !(human_length > 0))
        throw InputError("retarget: scale 0 (auto) needs the middle finger of the human ('" + h.name +
                         "') and robot hands (keypoints 0 and 12); give retarget.scale");
      o.scale = robot_length / human_length;
    }
    const Retargeter retargeter(e.scene, e.hand, o);
    // The first frame starts from the experiment's initial fingers, the palm placed where it best
    // fits the human keypoints: the basin then does not depend on which way the world points.
    std::vector<double> start = e.scene.hand_initial_qpos;
    retargeter.align_wrist(h.mano.data(), start);
    const ObjectModel& object = human.object(h.object_id);
    const ObjectSdf sdf(object);  // a hand-only capture's object: no penetration term
    const RetargetResult r = retargeter.solve(
        h.mano, start, RetargetObject{object.none() ? nullptr : &sdf, h.object_pos.data(), h.object_quat.data()});
    Reference robot = h;
    robot.dofs = e.scene.dof_count();
    robot.hand_qpos = r.qpos;
    out.sequences[i] = std::move(robot);
    if (!reports) return;
    RetargetReport& rep = made[i];
    rep.sequence = h.name;
    rep.frames = h.frames();
    rep.seconds = r.seconds;
    rep.iterations = r.iterations;
    rep.evaluations = r.evaluations;
    rep.scale = o.scale;
    rep.max_penetration = *std::max_element(r.penetration.begin(), r.penetration.end());
    rep.residuals = r.residuals;
    rep.penetration = r.penetration;
    rep.frames_at_lower = r.frames_at_lower;
    rep.frames_at_upper = r.frames_at_upper;
    const std::size_t M = retargeter.correspondences();
    for (std::size_t j = 0; j < M; ++j) {
      std::vector<double> v;
      for (std::size_t t = 0; t < rep.frames; ++t) v.push_back(r.residuals[t * M + j]);
      std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
      rep.median_residual.emplace_back(retargeter.keypoint_indices()[j], v[v.size() / 2]);
    }
  };
  Progress progress("retarget", static_cast<long>(n), "sequences");
  std::mutex progress_mutex;
  long done = 0;
  oneapi::tbb::task_arena arena(static_cast<int>(std::max(1u, threads)));
  arena.execute([&] {
    oneapi::tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
      retarget_one(i);
      const std::lock_guard<std::mutex> lock(progress_mutex);
      progress.update(++done);
    });
  });
  progress.finish();
  if (reports) std::move(made.begin(), made.end(), std::back_inserter(*reports));
  out.derive_object_symmetries();
  return out;
}

std::vector<std::string> joint_limit_warnings(const Scene& scene, const HandDescription& hand,
                                              const std::vector<RetargetReport>& reports) {
  const std::vector<std::string> names = dof_names(hand);
  const std::vector<double> lower = scene.dof_lower(), upper = scene.dof_upper();
  std::vector<std::string> out;
  std::ostringstream fingers;  // a finger on its limit is often a fully open or closed finger: one line
  for (std::size_t d = 0; d < names.size(); ++d)
    for (const bool at_upper : {false, true}) {
      std::size_t on = 0, frames = 0, worst = 0;
      const RetargetReport* worst_sequence = nullptr;
      for (const RetargetReport& r : reports) {
        const std::size_t n = d < r.frames_at_lower.size() ? (at_upper ? r.frames_at_upper : r.frames_at_lower)[d] : 0;
        on += n, frames += r.frames;
        if (n > worst) worst = n, worst_sequence = &r;
      }
      if (on == 0) continue;
      const double share = 100.0 * static_cast<double>(on) / static_cast<double>(frames);
      std::ostringstream m;
      m << std::fixed << std::setprecision(d < 3 ? 3 : 2);
      if (d >= 6) {
        fingers << (fingers.tellp() > 0 ? ", " : "") << names[d] << ' ' << (at_upper ? "upper" : "lower") << ' '
                << std::setprecision(0) << std::fixed << share << " %";
        continue;
      }
      m << "joint '" << names[d] << "' sits on its " << (at_upper ? "upper" : "lower") << " limit ("
        << (at_upper ? upper : lower)[d] << (d < 3 ? " m" : " rad") << ") in " << on << " of " << frames << " frames ("
        << std::setprecision(0) << share << " %); most in '" << worst_sequence->sequence << "' (" << worst << " of "
        << worst_sequence->frames << ")";
      if (d < 3) m << ": the capture's wrist leaves the hand's reach; move the scene (an importer's --table-height) or widen the range";
      out.push_back(m.str());
    }
  if (fingers.tellp() > 0)
    out.push_back("finger joints on a limit (share of frames): " + fingers.str() +
                  "; a fully open or closed finger sits there, large residuals on that finger mean the hand cannot follow");
  return out;
}

}  // namespace dt
