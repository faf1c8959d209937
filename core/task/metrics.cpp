#include "core/task/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/common/statistics.hpp"

namespace dt {

namespace {

// An object whose centre is this far below the table top is off the table (a resting object's
// centre is always above it).
constexpr double kFallMargin = 0.02;  // m

double bounded(double v, double bound) { return std::isfinite(v) ? std::min(v, bound) : bound; }

}  // namespace

const std::vector<SuccessThreshold>& default_thresholds() {
  static const std::vector<SuccessThreshold> t = {{0.10, 20.0 * M_PI / 180.0, 0.8}, {0.10, 40.0 * M_PI / 180.0, 1.2}};
  return t;
}

std::string threshold_label(const SuccessThreshold& t) {
  std::ostringstream s;
  s << std::lround(100 * t.translation_m) << "cm-" << std::lround(t.rotation_rad * 180.0 / M_PI) << "deg-" << t.hand;
  return s.str();
}

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::completed: return "completed";
    case Outcome::terminated: return "terminated";
    case Outcome::fell: return "fell";
    case Outcome::diverged: return "diverged";
  }
  return "?";
}

MetricsAccumulator MetricsAccumulator::for_table(bool table, double table_top_z) {
  return MetricsAccumulator(table ? table_top_z - kFallMargin : -std::numeric_limits<double>::infinity());
}

void MetricsAccumulator::add(const Pose& object, const Pose& object_ref, const RotationSymmetry& symmetry,
                             const double* hand, const double* hand_ref, std::size_t dofs) {
  ++frames_;
  const Eigen::Quaterniond wrist = quat_from_wrist_euler(hand[3], hand[4], hand[5]);
  const Eigen::Quaterniond wrist_ref = quat_from_wrist_euler(hand_ref[3], hand_ref[4], hand_ref[5]);
  const double wrist_t = (Eigen::Vector3d(hand[0], hand[1], hand[2]) -
                          Eigen::Vector3d(hand_ref[0], hand_ref[1], hand_ref[2])).norm();
  double f = 0;
  for (std::size_t d = 6; d < dofs; ++d) f += std::abs(hand[d] - hand_ref[d]);
  last_[0] = bounded(symmetric_rotation_angle(object.rotation, object_ref.rotation, symmetry), M_PI);
  last_[1] = bounded((object.position - object_ref.position).norm(), kMaxFrameTranslationError);
  last_[2] = bounded(0.5 * rotation_angle(wrist, wrist_ref) + 0.5 * wrist_t, M_PI);
  last_[3] = bounded(dofs > 6 ? f / static_cast<double>(dofs - 6) : 0.0, M_PI);
  rot_ += last_[0];
  trans_ += last_[1];
  wrist_ += last_[2];
  finger_ += last_[3];
  if (lost_ != Outcome::completed) return;
  if (!object.position.allFinite() || !object.rotation.coeffs().allFinite() ||
      object.position.norm() > kDivergedDistance)
    lost_ = Outcome::diverged;
  else if (object.position.z() < fall_z_)
    lost_ = Outcome::fell;
}

SequenceMetrics MetricsAccumulator::finish(const std::vector<SuccessThreshold>& thresholds,
                                           std::size_t reference_frames, bool terminated) const {
  SequenceMetrics m;
  m.tracked_frames = frames_;
  m.frames = std::max(frames_, reference_frames);
  m.outcome = lost_ != Outcome::completed ? lost_ : terminated ? Outcome::terminated : Outcome::completed;
  // Frames never simulated keep the errors of the last one.
  const double missing = static_cast<double>(m.frames - frames_);
  const double n = m.frames ? static_cast<double>(m.frames) : 1.0;
  m.rotation_error = (rot_ + missing * last_[0]) / n;
  m.translation_error = (trans_ + missing * last_[1]) / n;
  m.wrist_error = (wrist_ + missing * last_[2]) / n;
  m.finger_error = (finger_ + missing * last_[3]) / n;
  // An early end is a failure even when the frames before it tracked well.
  if (m.frames > frames_ && m.outcome == Outcome::completed) m.outcome = Outcome::terminated;
  for (const SuccessThreshold& t : thresholds)
    m.success.push_back(m.outcome == Outcome::completed && m.translation_error < t.translation_m &&
                        m.rotation_error < t.rotation_rad && 0.5 * m.wrist_error + 0.5 * m.finger_error < t.hand);
  return m;
}


SplitMetrics summarise(const std::string& split, const std::vector<SequenceMetrics>& sequences) {
  return summarise_where(split, sequences, [&](const SequenceMetrics& m) { return m.split == split; });
}

SplitMetrics summarise_every(const std::string& label, const std::vector<SequenceMetrics>& sequences) {
  return summarise_where(label, sequences, [](const SequenceMetrics&) { return true; });
}

SplitMetrics summarise_where(const std::string& label, const std::vector<SequenceMetrics>& sequences,
                             const std::function<bool(const SequenceMetrics&)>& counts) {
  SplitMetrics s;
  s.split = label;
  std::vector<double> r, t, w, f;
  std::size_t thresholds = 0;
  for (const SequenceMetrics& m : sequences) {
    if (!counts(m)) continue;
    ++s.sequences;
    s.terminated += m.outcome == Outcome::terminated;
    s.fell += m.outcome == Outcome::fell;
    s.diverged += m.outcome == Outcome::diverged;
    r.push_back(m.rotation_error);
    t.push_back(m.translation_error);
    w.push_back(m.wrist_error);
    f.push_back(m.finger_error);
    thresholds = std::max(thresholds, m.success.size());
  }
  s.rotation_error = median(r);
  s.translation_error = median(t);
  s.wrist_error = median(w);
  s.finger_error = median(f);
  s.success_rate.assign(thresholds, 0.0);
  for (const SequenceMetrics& m : sequences) {
    if (!counts(m)) continue;
    for (std::size_t k = 0; k < m.success.size(); ++k) s.success_rate[k] += m.success[k] ? 1.0 : 0.0;
  }
  for (double& v : s.success_rate) v = s.sequences ? 100.0 * v / static_cast<double>(s.sequences) : 0.0;
  return s;
}

}  // namespace dt
