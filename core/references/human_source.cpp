#include "core/references/human_source.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"
#include "core/references/retarget.hpp"
#include "core/scene/kinematics.hpp"
#include "core/scene/object_sdf.hpp"

namespace dt {
namespace {

// Average adult right hand, in the wrist frame (x along the fingers, y lateral with the thumb at -y,
// z out of the palm), metres and radians. Knuckle positions and phalanx lengths are rounded adult
// averages (hand length, wrist to middle fingertip, about 0.19 m); the flexion at full closure
// stays inside the human ranges (MCP 0-90 deg, PIP 0-110 deg, DIP 0-80 deg).
struct Finger {
  Eigen::Vector3d knuckle;
  double spread;      // rad about z, towards +y
  double length[3];   // proximal, middle, distal (to the tip)
};
const Finger kFingers[4] = {
    {{0.091, -0.021, 0.0}, -0.08, {0.039, 0.023, 0.021}},  // index
    {{0.094, 0.000, 0.0}, 0.00, {0.044, 0.027, 0.022}},    // middle
    {{0.088, 0.019, 0.0}, 0.08, {0.041, 0.026, 0.022}},    // ring
    {{0.080, 0.036, 0.0}, 0.16, {0.033, 0.019, 0.020}},    // pinky
};
constexpr double kFingerFlexion[3] = {1.40, 1.75, 1.10};  // MCP, PIP, DIP at closure 1 (80, 100, 63 deg)
const Eigen::Vector3d kThumbBase(0.026, -0.022, 0.012);    // keypoint 1 (CMC)
const Eigen::Vector3d kThumbRest(0.60, -0.70, 0.38);       // direction of the open thumb's metacarpal
constexpr double kThumbLength[3] = {0.040, 0.032, 0.027};  // metacarpal, proximal, distal
constexpr double kThumbOpposition = 0.70;                  // rad about x, the thumb rolling under the palm
constexpr double kThumbFlexion[3] = {0.35, 0.60, 0.90};    // CMC, MCP, IP at closure 1
// The palm's surface centre (soft tissue in front of the knuckles' plane), placed on the robot's.
const Eigen::Vector3d kPalmCentre(0.055, 0.008, 0.015);
constexpr double kDigitRadius = 0.009;  // a phalanx touches the object at this keypoint distance
constexpr double kUntouchedClosure = 0.85;  // a digit that touches nothing curls this far

Eigen::Vector3d bend(const Eigen::Vector3d& d, double angle) {
  const Eigen::Vector3d axis = d.cross(Eigen::Vector3d::UnitZ());  // towards +z (into the grasp)
  if (axis.norm() < 1e-9) return d;
  return Eigen::AngleAxisd(angle, axis.normalized()) * d;
}

// Keypoints of digit `k` (0 thumb, 1-4 index..pinky) into out[4] for a closure c.
void digit(int k, double c, Eigen::Vector3d out[4]) {
  if (k == 0) {
    Eigen::Vector3d d = Eigen::AngleAxisd(-kThumbOpposition * c, Eigen::Vector3d::UnitX()) * kThumbRest.normalized();
    out[0] = kThumbBase;
    for (int j = 0; j < 3; ++j) {
      d = bend(d, kThumbFlexion[j] * c);
      out[j + 1] = out[j] + kThumbLength[j] * d;
    }
    return;
  }
  const Finger& f = kFingers[k - 1];
  const Eigen::Vector3d base(std::cos(f.spread), std::sin(f.spread), 0.0);
  out[0] = f.knuckle;
  double phi = 0;
  for (int j = 0; j < 3; ++j) {
    phi += kFingerFlexion[j] * c;
    out[j + 1] = out[j] + f.length[j] * (std::cos(phi) * base + std::sin(phi) * Eigen::Vector3d::UnitZ());
  }
}

// Where the human wrist frame sits at a robot configuration: rotation (columns: fingers, lateral,
// palm normal) and origin.
struct WristFrame {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d origin;
  Eigen::Vector3d to_world(const Eigen::Vector3d& p) const { return origin + rotation * p; }
};

class Placement {
 public:
  explicit Placement(const Experiment& e) : e_(e) {
    const HandDescription& h = e.hand;
    finger_ = h.finger_axis.normalized();
    normal_ = h.palm_normal.normalized();
    if (!(finger_.norm() > 0.5) || !(normal_.norm() > 0.5) || std::abs(finger_.dot(normal_)) > 1e-6)
      throw InputError(h.plugin_name + ": the synthetic human source needs the hand's palm_normal and finger_axis");
  }

  WristFrame at(const double* q) const {
    const std::vector<double> qpos(q, q + e_.scene.dof_count());
    const std::vector<Pose> bodies = forward_kinematics(e_.scene, qpos);
    const Eigen::Matrix3d base = quat_from_wrist_euler(q[3], q[4], q[5]).toRotationMatrix();
    const Eigen::Vector3d f = base * finger_, n = base * normal_;
    WristFrame w;
    w.rotation << f, n.cross(f), n;
    const Eigen::Vector3d palm = link_point(e_.scene, bodies, e_.hand.palm_center.link, e_.hand.palm_center.offset);
    w.origin = palm - w.rotation * kPalmCentre;
    return w;
  }

 private:
  const Experiment& e_;
  Eigen::Vector3d finger_, normal_;
};

double closure_of(const Reference& r, std::size_t t) {
  const std::size_t D = r.dofs, last = r.frames() - 1;
  double done = 0, total = 0;
  for (std::size_t d = 6; d < D; ++d) {
    const double span = r.qpos(last)[d] - r.qpos(0)[d];
    done += span * (r.qpos(t)[d] - r.qpos(0)[d]);
    total += span * span;
  }
  return total > 1e-12 ? std::clamp(done / total, 0.0, 1.0) : 1.0;
}

}  // namespace

std::vector<double> human_hand_keypoints(const double closure[5]) {
  std::vector<double> out(63, 0.0);
  for (int k = 0; k < 5; ++k) {
    Eigen::Vector3d p[4];
    digit(k, closure[k], p);
    for (int j = 0; j < 4; ++j)
      for (int c = 0; c < 3; ++c) out[static_cast<std::size_t>(3 * (1 + 4 * k + j) + c)] = p[j][c];
  }
  return out;
}

double human_hand_length() {
  Eigen::Vector3d p[4];
  digit(2, 0.0, p);
  return p[3].norm();
}

ReferenceSet human_references(const Experiment& e, const ReferenceSet& robot) {
  const Placement placement(e);
  const Retargeter fk(e.scene, e.hand);  // the robot's keypoint links, to check the thumb's side
  ReferenceSet out;
  out.hand = kHumanHand;
  out.objects = robot.objects;
  for (const Reference& r : robot.sequences) {
    if (r.dofs != e.scene.dof_count())
      throw InputError("human source: reference '" + r.name + "' does not fit " + e.hand.plugin_name);
    const std::size_t T = r.frames();
    {
      // A right hand's thumb lies at -y of the wrist frame; a plugin whose frame says otherwise
      // would turn our right hand into a mirror image.
      const std::vector<double> robot_points = fk.robot_keypoints(r.qpos(0));
      const WristFrame w = placement.at(r.qpos(0));
      Eigen::Vector3d thumb = Eigen::Vector3d::Zero(), fingers = Eigen::Vector3d::Zero();
      int nf = 0;
      for (std::size_t j = 0; j < fk.correspondences(); ++j) {
        const int k = fk.keypoint_indices()[j];
        const Eigen::Vector3d p(robot_points[3 * j], robot_points[3 * j + 1], robot_points[3 * j + 2]);
        if (k == 4) thumb = p;
        if (k == 8 || k == 12 || k == 16 || k == 20) fingers += p, ++nf;
      }
      if (nf > 0 && w.rotation.col(1).dot(thumb - fingers / nf) > 0)
        throw InputError(e.hand.plugin_name + ": its palm_normal and finger_axis put the thumb on the little finger's "
                         "side of a right hand; the human source builds right hands");
    }
    // The grasp: each digit curls until it touches the object at the first fully closed frame.
    std::size_t grasp = T - 1;
    for (std::size_t t = 0; t < T; ++t)
      if (closure_of(r, t) > 0.999) {
        grasp = t;
        break;
      }
    const ObjectSdf sdf(robot.object(r.object_id));
    const WristFrame wg = placement.at(r.qpos(grasp));
    const Pose object = r.object_pose(grasp);
    double curl[5];
    for (int k = 0; k < 5; ++k) {
      curl[k] = kUntouchedClosure;
      for (double c = 0; c <= kUntouchedClosure + 1e-9; c += 0.01) {
        Eigen::Vector3d p[4];
        digit(k, c, p);
        bool touching = false;
        for (int j = 1; j < 4 && !touching; ++j)
          for (double s : {0.5, 1.0}) {
            const Eigen::Vector3d world = wg.to_world(p[j - 1] + s * (p[j] - p[j - 1]));
            if (sdf(Eigen::Vector3d(object.rotation.conjugate() * (world - object.position))) <= kDigitRadius)
              touching = true;
          }
        if (touching) {
          curl[k] = c;
          break;
        }
      }
    }
    Reference h;
    h.name = r.name;
    h.object_id = r.object_id;
    h.motion = r.motion;
    h.split = r.split;
    h.fps = r.fps;
    h.object_pos = r.object_pos;
    h.object_quat = r.object_quat;
    h.mano.resize(T * 63);
    for (std::size_t t = 0; t < T; ++t) {
      const double s = closure_of(r, t);
      const double c[5] = {s * curl[0], s * curl[1], s * curl[2], s * curl[3], s * curl[4]};
      const std::vector<double> local = human_hand_keypoints(c);
      const WristFrame w = placement.at(r.qpos(t));
      for (std::size_t i = 0; i < 21; ++i) {
        const Eigen::Vector3d p = w.to_world(Eigen::Vector3d(local[3 * i], local[3 * i + 1], local[3 * i + 2]));
        for (int k = 0; k < 3; ++k) h.mano[t * 63 + 3 * i + static_cast<std::size_t>(k)] = p[k];
      }
    }
    out.sequences.push_back(std::move(h));
  }
  out.derive_object_symmetries();
  return out;
}

}  // namespace dt
