// The paper's tracking metrics (DexTrack, reported as medians over a test set):
//   R_err    mean over frames of the angle between the object's and the reference's orientation (rad)
//   T_err    mean over frames of the object's position error (m; tables print cm)
//   E_wrist  mean over frames of 0.5 angle(wrist, wrist_ref) + 0.5 |t_wrist - t_wrist_ref|
//   E_finger mean over frames of (1/d) |theta_finger - theta_finger_ref|_1
//   success  T_err, R_err and 0.5 E_wrist + 0.5 E_finger all under a threshold triple, and the
//            sequence ran to its last frame.
//
// Sound under failure: a sequence that ends early (early termination, the object fell off the
// table, the simulation diverged) is a failure, and its missing frames count with the errors of its
// last frame, so its means describe the whole reference. A frame's object error counts at most
// kMaxFrameTranslationError (a flung object gives a bounded mean, not 35 574 cm), and non-finite
// values count as the bounds.
//
// The static-object floor: the rollout in which the hand sits exactly on the reference and the
// object never leaves its first pose, computed from the references alone. Any result that does not
// clear it measures nothing.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/common/pose.hpp"
#include "core/common/symmetry.hpp"

namespace dt {


inline constexpr double kMaxFrameTranslationError = 1.0;  // m
inline constexpr double kDivergedDistance = 10.0;         // m from the origin: the engine blew up

struct SuccessThreshold {
  double translation_m;
  double rotation_rad;
  double hand;  // bound on 0.5 E_wrist + 0.5 E_finger
};
// 10 cm - 20 deg - 0.8 and 10 cm - 40 deg - 1.2.
const std::vector<SuccessThreshold>& default_thresholds();
std::string threshold_label(const SuccessThreshold& t);  // "10cm-20deg-0.8"

// How a sequence ended. Everything but `completed` is a failure.
enum class Outcome { completed, terminated, fell, diverged };
const char* outcome_name(Outcome o);  // completed | terminated | fell | diverged

struct SequenceMetrics {
  std::string name, split, object, motion;
  std::size_t frames = 0;  // frames the errors average over (the whole reference but its first)
  std::size_t tracked_frames = 0;  // frames actually simulated before the sequence ended
  Outcome outcome = Outcome::completed;
  double rotation_error = 0, translation_error = 0, wrist_error = 0, finger_error = 0;
  std::vector<bool> success;  // one per threshold
  double episode_reward = 0;  // the reward summed over the episode, where an environment scored it
};

// Accumulates frame errors for one sequence; hand vectors are in the hand DoF order
// (3 wrist translations, 3 wrist rotations, fingers). `fall_below_z`: an object whose centre drops
// below this height has fallen off the table (the scene's table top, see for_table()).
class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(double fall_below_z = -std::numeric_limits<double>::infinity()) : fall_z_(fall_below_z) {}
  // The rule for a scene whose table top is at `table_top_z` (or none: no fall rule).
  static MetricsAccumulator for_table(bool table, double table_top_z);

  // One frame. The object's rotation error ignores the turns `symmetry` says its shape cannot show.
  void add(const Pose& object, const Pose& object_ref, const RotationSymmetry& symmetry, const double* hand,
           const double* hand_ref, std::size_t dofs);
  // The object fell or the simulation diverged at the last frame added: nothing more to track.
  bool lost() const { return lost_ != Outcome::completed; }
  // `reference_frames`: the frames the sequence should have had (0: those added). `terminated`: the
  // caller ended it early on its own rule.
  SequenceMetrics finish(const std::vector<SuccessThreshold>& thresholds, std::size_t reference_frames = 0,
                         bool terminated = false) const;

 private:
  double fall_z_;
  std::size_t frames_ = 0;
  double rot_ = 0, trans_ = 0, wrist_ = 0, finger_ = 0;
  double last_[4] = {0, 0, 0, 0};  // the last frame's errors: rotation, translation, wrist, finger
  Outcome lost_ = Outcome::completed;
};

struct SplitMetrics {
  std::string split;
  std::size_t sequences = 0;
  std::size_t terminated = 0, fell = 0, diverged = 0;  // sequences that ended early, by cause
  double rotation_error = 0, translation_error = 0, wrist_error = 0, finger_error = 0;  // medians
  std::vector<double> success_rate;  // percent, one per threshold
  std::size_t ended_early() const { return terminated + fell + diverged; }
};

// Medians and rates over the sequences of one split; over every sequence, under `label`; over
// those `counts` accepts.
SplitMetrics summarise(const std::string& split, const std::vector<SequenceMetrics>& sequences);
SplitMetrics summarise_every(const std::string& label, const std::vector<SequenceMetrics>& sequences);
SplitMetrics summarise_where(const std::string& label, const std::vector<SequenceMetrics>& sequences,
                             const std::function<bool(const SequenceMetrics&)>& counts);


}  // namespace dt
