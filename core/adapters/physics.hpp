// C++ adapters over a physics plugin's vtable: statuses become PluginError, handles are owned.
// A World keeps its PhysicsModel alive, and the model keeps the plugin's library loaded.
#pragma once

#include <dextrack/dt_physics.h>

#include <memory>
#include <string>
#include <vector>

#include "core/host/plugin_host.hpp"
#include "core/scene/scene.hpp"

namespace dt {

class World;

class PhysicsModel : public std::enable_shared_from_this<PhysicsModel> {
 public:
  // Compiles the scene with the plugin (which must be a physics plugin).
  static std::shared_ptr<PhysicsModel> compile(std::shared_ptr<const Plugin> plugin, const Scene& scene);
  ~PhysicsModel();
  PhysicsModel(const PhysicsModel&) = delete;
  PhysicsModel& operator=(const PhysicsModel&) = delete;

  std::unique_ptr<World> create_world();
  const Plugin& plugin() const { return *plugin_; }
  bool has(uint64_t capability) const { return plugin_->has(capability); }
  std::size_t dof_count() const { return dof_count_; }
  std::size_t body_count() const { return body_count_; }
  uint32_t state_size() const;               // throws if the plugin cannot save state
  void export_native(const std::string& path) const;

 private:
  friend class World;
  friend class Renderer;
  PhysicsModel(std::shared_ptr<const Plugin> plugin, dt_physics_vtable vtable);
  void check(int32_t status, const char* what) const { check_status(status, *plugin_, what, vt_.last_error); }

  std::shared_ptr<const Plugin> plugin_;
  dt_physics_vtable vt_{};
  dt_physics_model* handle_ = nullptr;
  std::size_t dof_count_ = 0;
  std::size_t body_count_ = 0;
};

// Caller-owned buffers for one world's neutral state.
struct WorldState {
  std::vector<double> hand_qpos, hand_qvel;
  double object_pose[7] = {0, 0, 0, 1, 0, 0, 0};
  double object_velocity[6] = {0, 0, 0, 0, 0, 0};
  std::vector<double> body_poses;  // body_count x 7
  std::vector<dt_contact> contacts;
  std::size_t contact_count = 0;   // found; contacts holds the first contacts.size()
  double time_s = 0.0;

  // Sizes the buffers once, so that reading state in a loop allocates nothing.
  WorldState(std::size_t dofs, std::size_t bodies, std::size_t contact_capacity = 64);
};

class World {
 public:
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  void reset(const std::vector<double>& hand_qpos, const double* object_pose7 = nullptr);
  void set_targets(const double* targets, std::size_t n) {
    model_->check(vt_->set_targets(handle_, targets, static_cast<uint32_t>(n)), "set_targets");
  }
  void step(unsigned substeps) { model_->check(vt_->step(handle_, substeps), "step"); }
  void read(WorldState& state, bool with_contacts = true);
  void save(std::vector<double>& buffer);  // resized to the model's state size
  void restore(const std::vector<double>& buffer);
  const PhysicsModel& model() const { return *model_; }

 private:
  friend class PhysicsModel;
  World(std::shared_ptr<PhysicsModel> model, dt_physics_world* handle);

  std::shared_ptr<PhysicsModel> model_;
  const dt_physics_vtable* vt_;
  dt_physics_world* handle_;
};

// An offscreen renderer of a model's scene (capability render); keeps the model alive.
class Renderer {
 public:
  // Throws if the plugin cannot render.
  Renderer(std::shared_ptr<PhysicsModel> model, int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // One picture, RGB rows from the top, width x height x 3 bytes.
  void draw(const dt_render_view& view, std::vector<unsigned char>& rgb);
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  std::shared_ptr<PhysicsModel> model_;
  dt_physics_renderer* handle_ = nullptr;
  int width_, height_;
};

}  // namespace dt
