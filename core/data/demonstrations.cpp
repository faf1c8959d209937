#include "core/data/demonstrations.hpp"

#include <cmath>
#include <filesystem>

#include "core/data/hdf5_reader.hpp"
#include "core/data/hdf5_writer.hpp"

namespace dt {

namespace {
constexpr const char* kSchema = "dextrack.demonstrations";
}

void write_demonstrations(const std::string& path, const std::string& hand, const std::vector<std::string>& dof_names,
                          const std::vector<Demonstration>& demos) {
  using namespace hdf5;
  write_atomically(path, [&](hid_t file) {
    write_attr(file, "schema", std::string(kSchema));
    write_attr(file, "version", 1.0);
    write_attr(file, "hand", hand);
    write_attr(file, "dof_names", dof_names);
    Handle all = create_group(file, "demonstrations");
    for (const Demonstration& d : demos) {
      Handle g = create_group(all.get(), d.reference);
      const hsize_t frames = d.rewards.size();
      write_attr(g.get(), "reference", d.reference);
      write_attr(g.get(), "tracker", d.tracker);
      write_attr(g.get(), "wall_s", d.wall_s);
      write_attr(g.get(), "episode_reward", d.episode_reward);
      write_attr(g.get(), "success", d.success ? 1.0 : 0.0);
      write_attr(g.get(), "T_err_m", d.metrics.translation_error);
      write_attr(g.get(), "R_err_rad", d.metrics.rotation_error);
      write_attr(g.get(), "E_wrist", d.metrics.wrist_error);
      write_attr(g.get(), "E_finger", d.metrics.finger_error);
      write_dataset(g.get(), "hand_qpos", d.qpos, {frames, d.dofs}, {"the simulated hand's joint positions after each control step (dof_names order)", "m (wrist x, y, z), rad (the rest)"});
      write_dataset(g.get(), "object_pose", d.object, {frames, 7}, {"the simulated object's pose after each control step: position 3, quaternion w x y z (world frame)", "m, -"});
      write_dataset(g.get(), "targets", d.targets, {frames, d.dofs}, {"the PD position targets the tracker sent at each control step (dof_names order)", "m (wrist x, y, z), rad (the rest)"});
      write_dataset(g.get(), "actions", d.actions, {frames, d.dofs}, {"the residual actions that give those targets from the reference (the action rule of policy.json)", "[-1, 1]"});
      write_dataset(g.get(), "rewards", d.rewards, {frames}, {"the tracking reward of each control step (DexTrack's reward, unscaled)", "-"});
      std::vector<double> dones(frames, 0.0);
      if (frames > 0) dones.back() = 1.0;
      write_dataset(g.get(), "dones", dones, {frames}, {"1 at the demonstration's last control step (the reference's end), else 0", "-"});
    }
  });
}

DemonstrationSet read_demonstrations(const std::string& path) {
  using namespace hdf5;
  quiet();
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such demonstrations file");
  const Reader rd(path);
  Handle file = rd.open();
  const std::string schema = rd.attr_string(file.get(), "schema", "/");
  if (schema != kSchema) rd.fail("/", "schema is '" + schema + "', expected '" + kSchema + "'");
  DemonstrationSet set;
  set.hand = rd.attr_string(file.get(), "hand", "/");
  set.dof_names = rd.attr_strings(file.get(), "dof_names", "/");
  const hsize_t D = set.dof_names.size();
  if (H5Lexists(file.get(), "demonstrations", H5P_DEFAULT) <= 0) rd.fail("/", "missing group 'demonstrations'");
  Handle all(H5Gopen2(file.get(), "demonstrations", H5P_DEFAULT), H5Gclose);
  for (const std::string& name : rd.children(all.get())) {
    Handle g(H5Gopen2(all.get(), name.c_str(), H5P_DEFAULT), H5Gclose);
    const std::string where = "demonstrations/" + name;
    Demonstration d;
    d.reference = name;
    d.dofs = D;
    d.episode_reward = rd.attr_double(g.get(), "episode_reward", where);
    d.success = rd.attr_double(g.get(), "success", where) > 0.5;
    if (rd.has_attr(g.get(), "tracker")) d.tracker = rd.attr_string(g.get(), "tracker", where);
    if (rd.has_attr(g.get(), "wall_s")) d.wall_s = rd.attr_double(g.get(), "wall_s", where);
    d.metrics.translation_error = rd.attr_double(g.get(), "T_err_m", where);
    d.metrics.rotation_error = rd.attr_double(g.get(), "R_err_rad", where);
    hsize_t rows = 0, n = 0;
    d.rewards = rd.dataset(g.get(), "rewards", {}, rows, where);
    d.qpos = rd.dataset(g.get(), "hand_qpos", {D}, n, where);
    d.object = rd.dataset(g.get(), "object_pose", {7}, n, where);
    d.targets = rd.dataset(g.get(), "targets", {D}, n, where);
    if (n != rows) rd.fail(where, "targets has " + std::to_string(n) + " rows, rewards " + std::to_string(rows));
    d.actions = rd.dataset(g.get(), "actions", {D}, n, where);
    if (n != rows) rd.fail(where, "actions has " + std::to_string(n) + " rows, rewards " + std::to_string(rows));
    set.by_reference[name] = std::move(d);
  }
  return set;
}

bool better_demonstration(const Demonstration& a, const Demonstration& b) {
  return a.success != b.success ? a.success : a.episode_reward > b.episode_reward;
}

double action_roughness(const Demonstration& d) {
  const std::size_t T = d.dofs ? d.actions.size() / d.dofs : 0;
  if (T < 2) return 0.0;
  double change = 0, level = 0;
  for (std::size_t i = 0; i < T * d.dofs; ++i) {
    level += d.actions[i] * d.actions[i];
    if (i >= d.dofs) change += (d.actions[i] - d.actions[i - d.dofs]) * (d.actions[i] - d.actions[i - d.dofs]);
  }
  if (level <= 0) return 0.0;
  return std::sqrt(change / static_cast<double>(T - 1)) / std::sqrt(level / static_cast<double>(T));
}

}  // namespace dt
