#include "core/common/symmetry.hpp"

#include <dextrack/dt_scene.h>

#include <algorithm>
#include <cmath>

namespace dt {

double rotation_angle(const Eigen::Quaterniond& q, const Eigen::Quaterniond& r) {
  return 2.0 * std::asin(std::min(1.0, (q * r.conjugate()).vec().norm()));
}

RotationSymmetry RotationSymmetry::of_primitive(int type, const Eigen::Vector3d& size, const Eigen::Quaterniond& in_object) {
  RotationSymmetry s;
  if (type == DT_GEOM_SPHERE) {
    s.kind = Kind::full;
  } else if (type == DT_GEOM_CAPSULE || type == DT_GEOM_CYLINDER) {
    s.kind = Kind::axial;
    s.axis = (in_object * Eigen::Vector3d::UnitZ()).normalized();
  } else if (type == DT_GEOM_BOX) {
    // The 24 proper signed permutations of the box's axes; those that carry every half-extent onto
    // an equal one map the box onto itself (4 for three distinct extents, 8 for two equal, 24 for a
    // cube). The identity comes first.
    s.kind = Kind::discrete;
    const double tolerance = 1e-3 * size.maxCoeff();
    const int perms[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
    for (const auto& p : perms)
      for (int signs = 0; signs < 8; ++signs) {
        Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
        bool fits = true;
        for (int i = 0; i < 3; ++i) {
          m(i, p[i]) = (signs >> i) & 1 ? -1.0 : 1.0;
          fits = fits && std::abs(size[i] - size[p[i]]) <= tolerance;
        }
        if (!fits || m.determinant() < 0) continue;
        s.turns[s.turn_count++] = (in_object * Eigen::Quaterniond(m) * in_object.conjugate()).normalized();
      }
  }
  return s;
}

double symmetric_rotation_angle(const Eigen::Quaterniond& q, const Eigen::Quaterniond& r, const RotationSymmetry& s) {
  switch (s.kind) {
    case RotationSymmetry::Kind::full: return 0.0;
    case RotationSymmetry::Kind::axial: {
      // The turn about the axis is free: what is left is the angle between the two axes (either
      // end, where the ends look alike).
      const double c = (q * s.axis).dot(r * s.axis);
      return std::acos(std::clamp(s.ends_alike ? std::abs(c) : c, -1.0, 1.0));
    }
    case RotationSymmetry::Kind::discrete: {
      double best = M_PI;
      for (std::size_t k = 0; k < s.turn_count; ++k) best = std::min(best, rotation_angle(q * s.turns[k], r));
      return best;
    }
    case RotationSymmetry::Kind::none: break;
  }
  return rotation_angle(q, r);
}

Eigen::Quaterniond nearest_equivalent(const Eigen::Quaterniond& q, const Eigen::Quaterniond& r, const RotationSymmetry& s) {
  switch (s.kind) {
    case RotationSymmetry::Kind::full: return r;
    case RotationSymmetry::Kind::axial: {
      // Every orientation taking the axis where q takes it looks like q; the nearest r is r followed
      // (in r's frame) by the smallest turn of the axis onto q's direction (or its reverse).
      Eigen::Vector3d to = r.conjugate() * (q * s.axis);
      if (s.ends_alike && to.dot(s.axis) < 0) to = -to;
      return (r * Eigen::Quaterniond::FromTwoVectors(s.axis, to)).normalized();
    }
    case RotationSymmetry::Kind::discrete: {
      std::size_t best = 0;
      for (std::size_t k = 1; k < s.turn_count; ++k)
        if (rotation_angle(q * s.turns[k], r) < rotation_angle(q * s.turns[best], r)) best = k;
      return s.turn_count > 0 ? (q * s.turns[best]).normalized() : q;
    }
    case RotationSymmetry::Kind::none: break;
  }
  return q;
}

}  // namespace dt
