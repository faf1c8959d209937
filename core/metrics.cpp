#include "core/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace dt {

double rotation_angle(const Eigen::Quaterniond& q, const Eigen::Quaterniond& r) {
  const Eigen::Quaterniond d = q * r.conjugate();
  return 2.0 * std::asin(std::min(1.0, d.vec().norm()));
}

const std::vector<SuccessThreshold>& default_thresholds() {
  static const std::vector<SuccessThreshold> t = {{0.10, 20.0 * M_PI / 180.0, 0.8}, {0.10, 40.0 * M_PI / 180.0, 1.2}};
  return t;
}

void MetricsAccumulator::add(const Pose& object, const Pose& object_ref, const double* hand, const double* hand_ref,
                             std::size_t dofs) {
  ++frames_;
  rot_ += rotation_angle(object.rotation, object_ref.rotation);
  trans_ += (object.position - object_ref.position).norm();
  const Eigen::Quaterniond wrist = quat_from_wrist_euler(hand[3], hand[4], hand[5]);
  const Eigen::Quaterniond wrist_ref = quat_from_wrist_euler(hand_ref[3], hand_ref[4], hand_ref[5]);
  const double wrist_t = (Eigen::Vector3d(hand[0], hand[1], hand[2]) -
                          Eigen::Vector3d(hand_ref[0], hand_ref[1], hand_ref[2])).norm();
  wrist_ += 0.5 * rotation_angle(wrist, wrist_ref) + 0.5 * wrist_t;
  double f = 0;
  for (std::size_t d = 6; d < dofs; ++d) f += std::abs(hand[d] - hand_ref[d]);
  finger_ += dofs > 6 ? f / static_cast<double>(dofs - 6) : 0.0;
}

SequenceMetrics MetricsAccumulator::finish(const std::vector<SuccessThreshold>& thresholds) const {
  SequenceMetrics m;
  m.frames = frames_;
  const double n = frames_ ? static_cast<double>(frames_) : 1.0;
  m.rotation_error = rot_ / n;
  m.translation_error = trans_ / n;
  m.wrist_error = wrist_ / n;
  m.finger_error = finger_ / n;
  for (const SuccessThreshold& t : thresholds)
    m.success.push_back(m.translation_error < t.translation_m && m.rotation_error < t.rotation_rad &&
                        0.5 * m.wrist_error + 0.5 * m.finger_error < t.hand);
  return m;
}

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

SplitMetrics summarise(const std::string& split, const std::vector<SequenceMetrics>& sequences) {
  SplitMetrics s;
  s.split = split;
  std::vector<double> r, t, w, f;
  std::size_t thresholds = 0;
  for (const SequenceMetrics& m : sequences) {
    if (m.split != split && split != "all") continue;
    ++s.sequences;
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
    if (m.split != split && split != "all") continue;
    for (std::size_t k = 0; k < m.success.size(); ++k) s.success_rate[k] += m.success[k] ? 1.0 : 0.0;
  }
  for (double& v : s.success_rate) v = s.sequences ? 100.0 * v / static_cast<double>(s.sequences) : 0.0;
  return s;
}

}  // namespace dt
