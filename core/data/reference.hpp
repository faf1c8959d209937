// Kinematic references: where the hand's DoF and the object should be at each frame. A
// ReferenceSet is what a dataset file holds (schema: docs/reference-format.md).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/common/pose.hpp"
#include "core/scene/object_model.hpp"

namespace dt {

struct Reference {
  std::string name;
  std::string object_id;
  std::string motion;  // label: lift, pour, ... ("" if unknown)
  std::string split;   // train | S0 | S1 | S2 | S3 | ...
  double fps = 60.0;
  std::size_t dofs = 0;
  std::vector<double> hand_qpos;    // frames x dofs, row-major
  std::vector<double> object_pos;   // frames x 3
  std::vector<double> object_quat;  // frames x 4 (w, x, y, z)
  std::vector<double> mano;         // frames x 21 x 3, or empty
  std::vector<double> contacts;     // frames: hand-object contacts (recorded rollouts), or empty
  // Recorded rollouts: the action that led to each frame and the reward it earned (frames x dofs,
  // frames; frame 0, the reset, has zeros), or empty.
  std::vector<double> actions, rewards;
  // The turns its object's shape cannot show (symmetry_of the set's object): derived when a set is
  // read or made (ReferenceSet::derive_object_symmetries), not stored; none by default.
  RotationSymmetry object_symmetry;

  std::size_t frames() const { return dofs ? hand_qpos.size() / dofs : mano.size() / 63; }
  const double* qpos(std::size_t t) const { return hand_qpos.data() + t * dofs; }
  Pose object_pose(std::size_t t) const;
};

// The hand name of human references: MANO keypoints, no robot joints.
inline constexpr const char* kHumanHand = "mano";

struct ReferenceSet {
  std::string path;                    // the file it was read from ("" for a set made in memory)
  std::string hand;                    // the hand plugin the joints belong to, or kHumanHand
  std::vector<std::string> dof_names;  // the hand's DoF order
  std::map<std::string, ObjectModel> objects;
  std::vector<Reference> sequences;

  const ObjectModel& object(const std::string& id) const;
  std::vector<const Reference*> split(const std::string& name) const;
  std::vector<std::string> split_names() const;  // in first-seen order
  const Reference* find(const std::string& name) const;  // null if absent
  std::string origin() const { return path.empty() ? "the references" : path; }  // for messages
  // Sets every sequence's object_symmetry from its object (none where the set lacks it).
  void derive_object_symmetries();
};

// Limits the reader checks joint values against (from the hand's scene).
struct JointLimits {
  std::vector<double> lower, upper;
};

struct ReadOptions {
  double fps = 60.0;           // sequences at another rate are refused
  const JointLimits* limits = nullptr;  // values outside are clamped, with a warning
  std::string expected_hand;   // refuse a file made for another hand ("" = any)
  std::vector<std::string> expected_dof_names;  // refuse another joint order (empty = any)
};

// Atomic: writes path.tmp.<pid>, then renames.
void write_references(const std::string& path, const ReferenceSet& set);
// Validates everything; throws InputError naming the file, sequence and field.
ReferenceSet read_references(const std::string& path, const ReadOptions& options);

}  // namespace dt
