// The paper's tracking metrics (DexTrack, reported as medians over a test set):
//   R_err    mean over frames of the angle between the object's and the reference's orientation (rad)
//   T_err    mean over frames of the object's position error (m; tables print cm)
//   E_wrist  mean over frames of 0.5 angle(wrist, wrist_ref) + 0.5 |t_wrist - t_wrist_ref|
//   E_finger mean over frames of (1/d) |theta_finger - theta_finger_ref|_1
//   success  T_err, R_err and 0.5 E_wrist + 0.5 E_finger all under a threshold triple.
#pragma once

#include <string>
#include <vector>

#include "core/pose.hpp"

namespace dt {

// angle(q, r) = 2 asin(min(1, |xyz(q r*)|)), in [0, pi].
double rotation_angle(const Eigen::Quaterniond& q, const Eigen::Quaterniond& r);

struct SuccessThreshold {
  double translation_m;
  double rotation_rad;
  double hand;  // bound on 0.5 E_wrist + 0.5 E_finger
};
// 10 cm - 20 deg - 0.8 and 10 cm - 40 deg - 1.2.
const std::vector<SuccessThreshold>& default_thresholds();

struct SequenceMetrics {
  std::string name, split, object, motion;
  std::size_t frames = 0;
  double rotation_error = 0, translation_error = 0, wrist_error = 0, finger_error = 0;
  std::vector<bool> success;  // one per threshold
};

// Accumulates frame errors for one sequence; hand vectors are in the hand DoF order
// (3 wrist translations, 3 wrist rotations, fingers).
class MetricsAccumulator {
 public:
  void add(const Pose& object, const Pose& object_ref, const double* hand, const double* hand_ref, std::size_t dofs);
  SequenceMetrics finish(const std::vector<SuccessThreshold>& thresholds) const;

 private:
  std::size_t frames_ = 0;
  double rot_ = 0, trans_ = 0, wrist_ = 0, finger_ = 0;
};

struct SplitMetrics {
  std::string split;
  std::size_t sequences = 0;
  double rotation_error = 0, translation_error = 0, wrist_error = 0, finger_error = 0;  // medians
  std::vector<double> success_rate;  // percent, one per threshold
};

SplitMetrics summarise(const std::string& split, const std::vector<SequenceMetrics>& sequences);

}  // namespace dt
