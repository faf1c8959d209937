// Retargeting: per frame, the hand's DoF that put the robot's keypoint links (the hand plugin's
// MANO correspondences) on the 21 human keypoints. A bounded nonlinear least-squares problem
// solved with Ceres (Levenberg-Marquardt, automatic derivatives through our own kinematics):
//   sum_i w_i |p_i(q) - s * k_i|^2  +  lambda |q - q_previous|^2,  lower <= q <= upper
// warm-started from the previous frame. The human keypoints are scaled by `scale` about the
// wrist keypoint (robot hands are larger than human ones).
#pragma once

#include <vector>

#include "core/experiment.hpp"
#include "core/hand.hpp"
#include "core/reference.hpp"
#include "core/scene.hpp"

namespace dt {

struct RetargetOptions {
  double smoothness = 1e-3;  // lambda, per DoF (rad^2 or m^2 against m^2 of keypoint error)
  double scale = 1.0;        // human keypoints scaled about the wrist keypoint
  int max_iterations = 50;
};

struct RetargetResult {
  std::vector<double> qpos;       // frames x dofs
  std::vector<double> residuals;  // frames x correspondences: keypoint distance (m)
  double seconds = 0;
};

class Retargeter {
 public:
  Retargeter(const Scene& scene, const HandDescription& hand, RetargetOptions options = {});
  ~Retargeter();
  Retargeter(const Retargeter&) = delete;
  Retargeter& operator=(const Retargeter&) = delete;

  // keypoints: frames x 21 x 3 (manopth/MediaPipe order, world, m); initial: the first frame's
  // starting guess (dofs values; empty = the scene's initial configuration).
  RetargetResult solve(const std::vector<double>& keypoints, const std::vector<double>& initial = {}) const;
  // The robot's keypoint positions for q (correspondences x 3), by the same kinematics.
  std::vector<double> robot_keypoints(const double* q) const;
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
  std::vector<std::pair<int, double>> median_residual;  // (MANO keypoint, median distance m)
};

// Human references (hand kHumanHand) to robot references for the experiment's hand: the objects
// and their trajectories are kept, the hand DoF come from retargeting the keypoints.
ReferenceSet retarget_references(const Experiment& experiment, const ReferenceSet& human, const RetargetOptions& options,
                                 std::vector<RetargetReport>* reports = nullptr);

}  // namespace dt
