#include "core/data/reference.hpp"

#include <dextrack/dt_scene.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/common/error.hpp"
#include "core/common/log.hpp"
#include "core/data/hdf5_reader.hpp"
#include "core/data/hdf5_writer.hpp"

namespace dt {
namespace {

using namespace hdf5;

constexpr const char* kSchema = "dextrack.references";
constexpr int kSchemaVersion = 1;
constexpr double kMaxDistance = 100.0;    // m, from the world's origin
constexpr double kMaxJointValue = 100.0;  // rad or m (the wrist's translation)

void bounded(const Reader& rd, const std::vector<double>& values, double limit, const char* name, const std::string& where) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::abs(values[i]) > limit)
      rd.fail(where, std::string(name) + ": value " + std::to_string(values[i]) + " (element " + std::to_string(i) +
                         ") is beyond +-" + std::to_string(static_cast<int>(limit)) + " (a unit error or a damaged file)");
}

}  // namespace

Pose Reference::object_pose(std::size_t t) const {
  const double* p = object_pos.data() + 3 * t;
  const double* q = object_quat.data() + 4 * t;
  return {Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized()};
}

void ReferenceSet::derive_object_symmetries() {
  for (Reference& r : sequences) {
    const auto it = objects.find(r.object_id);
    r.object_symmetry = it == objects.end() ? RotationSymmetry{} : symmetry_of(it->second);
  }
}

const ObjectModel& ReferenceSet::object(const std::string& id) const {
  const auto it = objects.find(id);
  if (it == objects.end()) throw InputError("no object '" + id + "' in the reference set");
  return it->second;
}

std::vector<const Reference*> ReferenceSet::split(const std::string& name) const {
  std::vector<const Reference*> out;
  for (const Reference& r : sequences)
    if (r.split == name) out.push_back(&r);
  return out;
}

const Reference* ReferenceSet::find(const std::string& name) const {
  for (const Reference& r : sequences)
    if (r.name == name) return &r;
  return nullptr;
}

std::vector<std::string> ReferenceSet::split_names() const {
  std::vector<std::string> out;
  for (const Reference& r : sequences)
    if (std::find(out.begin(), out.end(), r.split) == out.end()) out.push_back(r.split);
  return out;
}

void write_references(const std::string& path, const ReferenceSet& set) {
  quiet();
  for (const Reference& r : set.sequences) {
    const std::size_t T = r.frames();
    auto check = [&](const char* field, std::size_t size, std::size_t width) {
      if (size != T * width)
        throw Error(path + ": sequence '" + r.name + "': " + field + " has " + std::to_string(size / width) +
                    " frames, hand_qpos " + std::to_string(T));
    };
    if (set.hand == kHumanHand && r.mano.size() != T * 63)
      throw Error(path + ": sequence '" + r.name + "': human references need mano_keypoints (T x 21 x 3)");
    if (r.dofs != set.dof_names.size() || r.hand_qpos.size() != T * r.dofs)
      throw Error(path + ": sequence '" + r.name + "': hand_qpos does not match the " +
                  std::to_string(set.dof_names.size()) + " DoF names");
    check("object_pos", r.object_pos.size(), 3);
    check("object_quat", r.object_quat.size(), 4);
    if (!r.mano.empty()) check("mano_keypoints", r.mano.size(), 63);
    if (!r.contacts.empty()) check("contacts", r.contacts.size(), 1);
    if (!r.actions.empty()) check("actions", r.actions.size(), r.dofs);
    if (!r.rewards.empty()) check("rewards", r.rewards.size(), 1);
  }
  write_atomically(path, [&](hid_t file) {
    write_attr(file, "schema", std::string(kSchema));
    write_attr(file, "version", static_cast<double>(kSchemaVersion));
    write_attr(file, "hand", set.hand);
    if (set.hand != kHumanHand) write_attr(file, "dof_names", set.dof_names);  // human references have none
    Handle objects = create_group(file, "objects");
    for (const auto& [id, o] : set.objects) {
      Handle g = create_group(objects.get(), id);
      write_attr(g.get(), "category", o.category);
      write_attr(g.get(), "density", o.density);
      write_attr(g.get(), "friction", o.friction);
      std::vector<double> parts;
      for (const ObjectPart& p : o.parts) {
        const Eigen::Quaterniond& q = p.pose.rotation;
        parts.insert(parts.end(), {static_cast<double>(p.type), p.size[0], p.size[1], p.size[2], p.pose.position[0],
                                   p.pose.position[1], p.pose.position[2], q.w(), q.x(), q.y(), q.z()});
      }
      write_dataset(g.get(), "parts", parts, {o.parts.size(), 11},
                    {"one row per part: type (dt_scene.h: 1 sphere, 2 box, 3 capsule, 4 cylinder, 5 convex mesh), size 3 (radius; box half-extents; radius, half-length along z), position 3, quaternion w x y z, in the object frame", "-, m, m, -"});
      if (!o.mesh_vertices.empty()) {
        write_dataset(g.get(), "mesh_vertices", o.mesh_vertices, {o.mesh_vertices.size() / 3, 3},
                      {"the convex mesh part's vertices in the object frame", "m"});
        write_dataset(g.get(), "mesh_faces", o.mesh_faces, {o.mesh_faces.size() / 3, 3},
                      {"triangles as indices into mesh_vertices (counter-clockwise seen from outside)", "index"});
      }
    }
    Handle sequences = create_group(file, "sequences");
    for (const Reference& r : set.sequences) {
      Handle g = create_group(sequences.get(), r.name);
      write_attr(g.get(), "object_id", r.object_id);
      write_attr(g.get(), "motion", r.motion);
      write_attr(g.get(), "split", r.split);
      write_attr(g.get(), "fps", r.fps);
      const hsize_t T = r.frames();
      if (r.dofs > 0)
        write_dataset(g.get(), "hand_qpos", r.hand_qpos, {T, r.dofs},
                      {"the hand's joint positions per frame, in the file's dof_names order (wrist x y z, roll pitch yaw, then the fingers)", "m (wrist x, y, z), rad (the rest)"});
      write_dataset(g.get(), "object_pos", r.object_pos, {T, 3}, {"the object's position per frame (world frame, z up)", "m"});
      write_dataset(g.get(), "object_quat", r.object_quat, {T, 4}, {"the object's orientation per frame, w x y z (world frame)", "-"});
      if (!r.mano.empty())
        write_dataset(g.get(), "mano_keypoints", r.mano, {T, 21, 3},
                      {"the human hand's 21 MANO keypoints per frame (wrist, then 4 per digit from thumb to little finger, base to tip; world frame)", "m"});
      if (!r.contacts.empty())
        write_dataset(g.get(), "contacts", r.contacts, {T}, {"1 where the hand touches the object in this frame, else 0", "-"});
      if (!r.actions.empty())
        write_dataset(g.get(), "actions", r.actions, {T, r.dofs},
                      {"the controller's action that led to this frame (the residual action rule; frame 0, the reset, 0)", "[-1, 1]"});
      if (!r.rewards.empty())
        write_dataset(g.get(), "rewards", r.rewards, {T},
                      {"the tracking reward earned by the step into this frame (frame 0, the reset, 0)", "-"});
    }
  });
}

namespace {

// The file's root: schema, hand and DoF order, checked against what the experiment expects.
ReferenceSet read_header(const Reader& rd, hid_t file, const ReadOptions& options) {
  const std::string schema = rd.attr_string(file, "schema", "/");
  if (schema != kSchema) rd.fail("/", "schema is '" + schema + "', expected '" + kSchema + "'");
  const double version = rd.attr_double(file, "version", "/");
  if (version != kSchemaVersion)
    rd.fail("/", "schema version " + std::to_string(version) + ", this reader knows version " +
                     std::to_string(kSchemaVersion));
  ReferenceSet set;
  set.hand = rd.attr_string(file, "hand", "/");
  if (!options.expected_hand.empty() && set.hand != options.expected_hand)
    rd.fail("/", "references are for hand '" + set.hand + "', the experiment uses '" + options.expected_hand + "'");
  const bool human = set.hand == kHumanHand;  // human references: keypoints instead of joints
  if (!human || rd.has_attr(file, "dof_names")) set.dof_names = rd.attr_strings(file, "dof_names", "/");
  const std::size_t dofs = set.dof_names.size();
  if (!human && !options.expected_dof_names.empty()) {
    if (set.dof_names.size() != options.expected_dof_names.size())
      rd.fail("/", "dof_names has " + std::to_string(dofs) + " entries, the hand has " +
                       std::to_string(options.expected_dof_names.size()) + " DoF");
    for (std::size_t d = 0; d < dofs; ++d)
      if (set.dof_names[d] != options.expected_dof_names[d])
        rd.fail("/", "dof_names[" + std::to_string(d) + "] is '" + set.dof_names[d] + "', the hand's DoF " +
                         std::to_string(d) + " is '" + options.expected_dof_names[d] +
                         "' (a file in another joint order; retarget or re-import it)");
  }
  if (options.limits && options.limits->lower.size() != dofs)
    rd.fail("/", "dof_names has " + std::to_string(dofs) + " entries, the hand has " +
                     std::to_string(options.limits->lower.size()) + " DoF");
  return set;
}

ObjectModel read_object(const Reader& rd, hid_t objects, const std::string& id) {
  const std::string where = "object '" + id + "'";
  Handle g(H5Gopen2(objects, id.c_str(), H5P_DEFAULT), H5Gclose);
  ObjectModel o;
  o.id = id;
  o.category = rd.attr_string(g.get(), "category", where);
  o.density = rd.attr_double(g.get(), "density", where);
  o.friction = rd.attr_double(g.get(), "friction", where);
  if (!(o.density > 0)) rd.fail(where, "density must be positive");
  hsize_t rows = 0;
  const std::vector<double> parts = rd.dataset(g.get(), "parts", {11}, rows, where);
  for (hsize_t i = 0; i < rows; ++i) {
    const double* p = parts.data() + 11 * i;
    ObjectPart part;
    part.type = static_cast<int>(p[0]);
    if (part.type < DT_GEOM_SPHERE || part.type > DT_GEOM_CYLINDER)
      rd.fail(where, "parts row " + std::to_string(i) + ": unknown primitive type " + std::to_string(p[0]));
    part.size = Eigen::Vector3d(p[1], p[2], p[3]);
    part.pose.position = Eigen::Vector3d(p[4], p[5], p[6]);
    part.pose.rotation = Eigen::Quaterniond(p[7], p[8], p[9], p[10]).normalized();
    o.parts.push_back(part);
  }
  hsize_t nv = 0, nf = 0;
  o.mesh_vertices = rd.dataset(g.get(), "mesh_vertices", {3}, nv, where, false);
  const std::vector<double> faces = rd.dataset(g.get(), "mesh_faces", {3}, nf, where, !o.mesh_vertices.empty());
  for (double f : faces) {
    if (f < 0 || f >= static_cast<double>(nv)) rd.fail(where, "mesh_faces: index out of range");
    o.mesh_faces.push_back(static_cast<int>(f));
  }
  if (o.parts.empty() && o.mesh_vertices.empty() && o.category != ObjectModel::kNone)
    rd.fail(where, "has neither parts nor a mesh (a hand-only capture's object has category 'none')");
  bounded(rd, parts, kMaxDistance, "parts", where);
  bounded(rd, o.mesh_vertices, kMaxDistance, "mesh_vertices", where);
  return o;
}

Reference read_sequence(const Reader& rd, hid_t sequences, const std::string& name, const ReferenceSet& set,
                        const ReadOptions& options, const std::string& path) {
  const bool human = set.hand == kHumanHand;
  const std::size_t dofs = set.dof_names.size();
  const std::string where = "sequence '" + name + "'";
  Handle g(H5Gopen2(sequences, name.c_str(), H5P_DEFAULT), H5Gclose);
  Reference r;
  r.name = name;
  r.dofs = dofs;
  r.object_id = rd.attr_string(g.get(), "object_id", where);
  if (!set.objects.count(r.object_id)) rd.fail(where, "object_id '" + r.object_id + "' is not in /objects");
  r.motion = rd.has_attr(g.get(), "motion") ? rd.attr_string(g.get(), "motion", where) : "";
  if (!rd.has_attr(g.get(), "split"))
    rd.fail(where, "missing attribute 'split' (every sequence names its split: train, val, S0 to S3, or the "
                   "importers' 'all')");
  r.split = rd.attr_string(g.get(), "split", where);
  if (r.split.empty()) rd.fail(where, "attribute 'split' is empty");
  r.fps = rd.attr_double(g.get(), "fps", where);
  if (!std::isfinite(r.fps) || std::abs(r.fps - options.fps) > 1e-9)
    rd.fail(where, "fps is " + std::to_string(r.fps) + ", the experiment runs at " + std::to_string(options.fps) +
                       " (resample the references)");
  hsize_t T = 0, t2 = 0, t3 = 0, t4 = 0;
  if (!human) r.hand_qpos = rd.dataset(g.get(), "hand_qpos", {dofs}, T, where);
  r.object_pos = rd.dataset(g.get(), "object_pos", {3}, t2, where);
  r.object_quat = rd.dataset(g.get(), "object_quat", {4}, t3, where);
  r.mano = rd.dataset(g.get(), "mano_keypoints", {21, 3}, t4, where, human);
  if (human) T = t4;
  if (T < 2) rd.fail(where, "needs at least 2 frames");
  hsize_t t5 = 0;
  r.contacts = rd.dataset(g.get(), "contacts", {}, t5, where, false);
  hsize_t t6 = 0, t7 = 0;
  if (!human) r.actions = rd.dataset(g.get(), "actions", {dofs}, t6, where, false);
  r.rewards = rd.dataset(g.get(), "rewards", {}, t7, where, false);
  // Magnitudes a tabletop scene can have: a value past them is a unit or a corruption error, and
  // would reach the metrics as inf.
  bounded(rd, r.hand_qpos, kMaxJointValue, "hand_qpos", where);
  bounded(rd, r.object_pos, kMaxDistance, "object_pos", where);
  bounded(rd, r.mano, kMaxDistance, "mano_keypoints", where);
  if (t2 != T || t3 != T || (!r.mano.empty() && t4 != T) || (!r.contacts.empty() && t5 != T) ||
      (!r.actions.empty() && t6 != T) || (!r.rewards.empty() && t7 != T))
    rd.fail(where, "datasets disagree on the number of frames (hand_qpos has " + std::to_string(T) + ")");
  for (hsize_t t = 0; t < T; ++t) {
    double* q = r.object_quat.data() + 4 * t;
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (std::abs(norm - 1.0) > 1e-3)
      rd.fail(where, "object_quat: frame " + std::to_string(t) + " is not a unit quaternion (norm " +
                         std::to_string(norm) + ")");
    for (int k = 0; k < 4; ++k) q[k] /= norm;
  }
  if (options.limits) {
    // Policy: values outside the hand's limits are clamped, with one warning per sequence.
    std::size_t clamped = 0;
    std::string first;
    for (hsize_t t = 0; t < T; ++t)
      for (std::size_t d = 0; d < dofs; ++d) {
        double& v = r.hand_qpos[t * dofs + d];
        const double c = std::clamp(v, options.limits->lower[d], options.limits->upper[d]);
        if (c != v && clamped++ == 0)
          first = "frame " + std::to_string(t) + " " + set.dof_names[d] + " = " + std::to_string(v);
        v = c;
      }
    if (clamped > 0)
      log::write(log::Level::warning, "references",
                 path + ": " + where + ": hand_qpos: clamped " + std::to_string(clamped) +
                     " value(s) into the joint limits (first: " + first + ")");
  }
  return r;
}

}  // namespace

ReferenceSet read_references(const std::string& path, const ReadOptions& options) {
  quiet();
  const Reader rd(path);
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such reference file");
  Handle file = rd.open();
  ReferenceSet set = read_header(rd, file.get(), options);
  set.path = path;

  if (H5Lexists(file.get(), "objects", H5P_DEFAULT) <= 0) rd.fail("/", "missing group 'objects'");
  Handle objects(H5Gopen2(file.get(), "objects", H5P_DEFAULT), H5Gclose);
  for (const std::string& id : rd.children(objects.get())) set.objects[id] = read_object(rd, objects.get(), id);

  if (H5Lexists(file.get(), "sequences", H5P_DEFAULT) <= 0) rd.fail("/", "missing group 'sequences'");
  Handle sequences(H5Gopen2(file.get(), "sequences", H5P_DEFAULT), H5Gclose);
  for (const std::string& name : rd.children(sequences.get()))
    set.sequences.push_back(read_sequence(rd, sequences.get(), name, set, options, path));
  // Before any command writes results of nothing.
  if (set.sequences.empty()) rd.fail("/", "holds no sequence (`dextrack generate` or an importer writes them)");
  set.derive_object_symmetries();
  return set;
}

}  // namespace dt
