// Retargeting: per frame, the hand's DoF that put the robot's keypoint links (the hand plugin's
// MANO correspondences) on the 21 human keypoints. A bounded nonlinear least-squares problem
// solved with Ceres (Levenberg-Marquardt, automatic derivatives through our own kinematics):
//   sum_i w_i |p_i(q) - s * k_i|^2  +  lambda |q - q_previous|^2
//     + mu sum_j max(0, clearance_t + r_j - sdf(c_j(q)))^2
//     + nu sum_{i touching} max(0, sdf(p_i(q)) - rho_i - g_i)^2,       lower <= q <= upper
// warm-started from the previous frame; the first frame starts from the rigid fit of the palm
// (align_wrist), so the solution does not depend on the world's yaw. The wrist angles stay
// continuous from frame to frame (no wrap at +-pi; the hands' wrist range spans two turns). The
// human keypoints are scaled by `scale` about the wrist keypoint (robot hands are larger than
// human ones); the last term, where the object is known, keeps the whole hand out of it: every
// collision geom of the hand as spheres (c_j, r_j), in every frame (sdf: core/object_sdf.hpp),
// and, while the human hand is clear of the object, as clear as it up to approach_clearance. The
// contact term holds each keypoint link whose human keypoint touches the object (gap g_i) that
// close to it: rho_i is how deep the link's point sits inside the link's own geometry.
#pragma once

#include <vector>

#include "core/data/reference.hpp"
#include "core/scene/hand_description.hpp"
#include "core/scene/object_sdf.hpp"
#include "core/scene/scene.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

struct RetargetOptions {
  double smoothness = 1e-3;  // lambda, per DoF (rad^2 or m^2 against m^2 of keypoint error)
  double scale = 1.0;        // human keypoints scaled about the wrist keypoint (retarget_references: 0 = auto)
  double penetration = 1000.0;  // mu, against m^2 of keypoint error; 0 = no penetration term
  double clearance = 0.0;     // m the hand's geometry keeps from the object's surface
  double approach_clearance = 0.01;  // m more, while the human hand is that far clear of the object
  // nu: where a human keypoint touches the object (its digit within kContactMargin of the surface),
  // the robot's keypoint link keeps the human's gap to it, against m^2 of keypoint error; 0 = off.
  // The keypoints are scaled about the wrist (robot hands are larger), which carries a grasping
  // digit's scaled keypoint off the surface: without this term the robot's fingers hover 1-2 cm
  // from what the human's hold, and a replay of the reference grips nothing.
  double contact = 0.0;  // 100 keeps the fingers on the object
  int max_iterations = 50;
};

// The object during a sequence, for the penetration term: its distance field and its pose per
// frame (frames x 3 positions, frames x 4 quaternions w, x, y, z).
struct RetargetObject {
  const ObjectSdf* sdf = nullptr;
  const double* position = nullptr;
  const double* quaternion = nullptr;
  // Frame t's world-to-object rotation and object position.
  Eigen::Matrix3d world_to_object(std::size_t t) const {
    const double* o = quaternion + 4 * t;
    return Eigen::Quaterniond(o[0], o[1], o[2], o[3]).normalized().conjugate().toRotationMatrix();
  }
  Eigen::Vector3d position_at(std::size_t t) const { return Eigen::Vector3d(position[3 * t], position[3 * t + 1], position[3 * t + 2]); }
};

struct RetargetResult {
  std::vector<double> qpos;       // frames x dofs
  std::vector<double> residuals;  // frames x correspondences: keypoint distance (m)
  std::vector<double> penetration;  // frames: deepest hand geometry inside the object (m; 0 = none)
  std::vector<std::size_t> frames_at_lower, frames_at_upper;  // dofs: frames the solution sits on that limit
  double seconds = 0;
  std::size_t iterations = 0, evaluations = 0;  // the solver's, summed over the frames
  std::size_t shadow_frames = 0;  // frames whose solution came from the shadow without the geometry
};

class Retargeter {
 public:
  Retargeter(const Scene& scene, const HandDescription& hand, RetargetOptions options = {});
  ~Retargeter();
  Retargeter(const Retargeter&) = delete;
  Retargeter& operator=(const Retargeter&) = delete;

  // keypoints: frames x 21 x 3 (manopth/MediaPipe order, world, m); initial: the first frame's
  // starting guess (dofs values; empty = the scene's initial configuration).
  RetargetResult solve(const std::vector<double>& keypoints, const std::vector<double>& initial = {},
                       const RetargetObject& object = {}) const;
  // The robot's keypoint positions for q (correspondences x 3), by the same kinematics.
  std::vector<double> robot_keypoints(const double* q) const;
  // Sets the wrist's 6 DoF of q (its fingers kept) to the palm pose that best fits one frame's
  // human keypoints (21 x 3, scaled as in solve): a weighted rigid fit of the keypoint links.
  void align_wrist(const double* frame_keypoints, std::vector<double>& q) const;
  // The deepest point of the hand's collision geometry inside the object at q (m; 0 = none).
  double deepest_penetration(const double* q, const ObjectSdf& sdf, const Eigen::Matrix3d& world_to_object,
                             const Eigen::Vector3d& object_position) const;
  // Hand targets that grip: per frame of `qpos` (frames x dofs, a retargeted reference), the
  // fingers moved so that every finger sphere within `touch` of the object's surface sits
  // `squeeze` inside it (least squares over the finger joints, within their limits, the wrist
  // held; frames where nothing touches keep their qpos). A reference retargeted from a human
  // capture rests the fingers on the object (the penetration term), and a PD hand that aims at
  // the surface presses with no force: these targets do.
  std::vector<double> squeeze_targets(const std::vector<double>& qpos, const RetargetObject& object, double squeeze,
                                      double touch) const;
  // The hand's collision geometry's smallest distance to the object's surface at q (m; negative:
  // inside it).
  double surface_gap(const double* q, const ObjectSdf& sdf, const Eigen::Matrix3d& world_to_object,
                     const Eigen::Vector3d& object_position) const;
  std::size_t hand_spheres() const;  // spheres standing for the hand's collision geometry
  std::size_t correspondences() const;
  const std::vector<int>& keypoint_indices() const;

  struct Chain;  // the kinematic tree (defined in retarget.cpp)

 private:
  std::unique_ptr<Chain> chain_;
  RetargetOptions options_;
};

struct RetargetReport {
  std::string sequence;
  std::size_t frames = 0;
  double seconds = 0;
  std::size_t iterations = 0, evaluations = 0;
  std::vector<std::pair<int, double>> median_residual;  // (MANO keypoint, median distance m)
  double max_penetration = 0;                           // m, over the frames
  double scale = 1;                                     // the scale used
  std::vector<double> residuals;    // frames x correspondences (m), in median_residual's order
  std::vector<double> penetration;  // frames (m)
  std::vector<std::size_t> frames_at_lower, frames_at_upper;  // dofs
};

// Wrist (keypoint 0) to middle fingertip (keypoint 12) of the robot hand at its initial
// configuration, by its MANO keypoint links (m; 0 if it declares either not).
double robot_hand_length(const Scene& scene, const HandDescription& hand);
// The human hand's wrist-to-middle-fingertip length along its bones (pose-invariant), at frame 0.
double human_middle_finger_length(const Reference& human);

// Human references (hand kHumanHand) to robot references for the experiment's hand: the objects
// and their trajectories are kept, the hand DoF come from retargeting the keypoints. options.scale
// 0 scales each sequence by robot_hand_length / human_middle_finger_length. Sequences are solved
// on `threads` threads, with a progress line; reports come in the input's order.
ReferenceSet retarget_references(const Experiment& experiment, const ReferenceSet& human, const RetargetOptions& options,
                                 std::vector<RetargetReport>* reports = nullptr, unsigned threads = 1);

// The retargeting options a config's retarget section gives.
RetargetOptions retarget_options(const RetargetConfig& config);

// One line per wrist DoF whose solutions sit on a joint limit in any frame (the joint, the limit,
// the share of frames, the worst sequence), and one line for the finger joints (joint and share).
// A silent clamp reads as a bad capture otherwise.
std::vector<std::string> joint_limit_warnings(const Scene& scene, const HandDescription& hand,
                                              const std::vector<RetargetReport>& reports);

}  // namespace dt
