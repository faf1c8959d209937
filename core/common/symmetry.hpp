// The turns an object's shape cannot show, and the rotation error that ignores them: a sphere's
// every turn; a capsule's or cylinder's turn about its axis, and end over end; a box's turns that
// map it onto itself. A camera (or a motion-capture marker set fitted to the shape) cannot tell
// these orientations apart, so neither do the metrics nor the reward.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstddef>

namespace dt {

struct RotationSymmetry {
  enum class Kind : unsigned char { none, full, axial, discrete };
  Kind kind = Kind::none;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // axial: unit, in the object frame
  bool ends_alike = true;  // axial: turned end over end it looks the same (a rod; not a spoon)
  // discrete: the turns (object frame) that map the shape onto itself, the identity first. Fixed
  // size, so that copying a symmetry allocates nothing.
  std::array<Eigen::Quaterniond, 24> turns{};
  std::size_t turn_count = 0;

  // The symmetry of one primitive of the given DT_GEOM_* type, size (dt_scene.h: radius; box
  // half-extents; radius and half-length along z) and orientation in the object frame.
  static RotationSymmetry of_primitive(int type, const Eigen::Vector3d& size, const Eigen::Quaterniond& in_object);
};

// angle(q, r) = 2 asin(min(1, |xyz(q r*)|)), in [0, pi]: the plain rotation angle.
double rotation_angle(const Eigen::Quaterniond& q, const Eigen::Quaterniond& r);

// The angle (rad, [0, pi]) of the smallest rotation between q and r, over the turns s cannot show:
// for Kind::none rotation_angle(q, r).
double symmetric_rotation_angle(const Eigen::Quaterniond& q, const Eigen::Quaterniond& r, const RotationSymmetry& s);

// The orientation nearest r that looks like q (q itself for Kind::none): what a grasp's turned
// object is, told apart only by the shape, when it is compared with (or put back to) r.
Eigen::Quaterniond nearest_equivalent(const Eigen::Quaterniond& q, const Eigen::Quaterniond& r, const RotationSymmetry& s);

}  // namespace dt
