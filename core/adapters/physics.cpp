#include "core/adapters/physics.hpp"

#include <dextrack/sdk.hpp>

#include <filesystem>

#include "core/adapters/plugin_instance.hpp"
#include "core/common/error.hpp"

namespace dt {

std::shared_ptr<PhysicsModel> PhysicsModel::compile(std::shared_ptr<const Plugin> plugin, const Scene& scene) {
  const auto vtable = plugin_vtable<dt_physics_vtable>(plugin.get(), DT_KIND_PHYSICS);
  std::shared_ptr<PhysicsModel> model(new PhysicsModel(std::move(plugin), vtable));
  const SceneView view(scene);
  model->check(model->vt_.model_create(view.get(), &model->handle_), "model_create");
  model->dof_count_ = scene.dof_count();
  model->body_count_ = scene.bodies.size();
  return model;
}

PhysicsModel::PhysicsModel(std::shared_ptr<const Plugin> plugin, dt_physics_vtable vtable)
    : plugin_(std::move(plugin)), vt_(vtable) {}

PhysicsModel::~PhysicsModel() {
  if (handle_ != nullptr) vt_.model_destroy(handle_);
}

std::unique_ptr<World> PhysicsModel::create_world() {
  dt_physics_world* w = nullptr;
  check(vt_.world_create(handle_, &w), "world_create");
  return std::unique_ptr<World>(new World(shared_from_this(), w));
}

uint32_t PhysicsModel::state_size() const {
  if (!has(DT_PHYSICS_CAP_SAVE_RESTORE) || vt_.state_size == nullptr)
    throw Error(plugin_->name + " cannot save and restore state (capability save_restore)");
  uint32_t n = 0;
  check(vt_.state_size(handle_, &n), "state_size");
  constexpr uint32_t kMaxState = 1u << 24;  // doubles: 128 MB, far above any world's state
  if (n == 0 || n > kMaxState)
    throw PluginError(DT_ERROR_GENERIC, plugin_->name + ": state_size " + std::to_string(n) + " doubles (expected 1 to " +
                                            std::to_string(kMaxState) + ")");
  return n;
}

void PhysicsModel::export_native(const std::string& path) const {
  if (!has(DT_PHYSICS_CAP_EXPORT_NATIVE) || vt_.export_native == nullptr)
    throw Error(plugin_->name + " cannot export its native model (capability export_native)");
  const std::filesystem::path target(path);
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path());
  check(vt_.export_native(handle_, path.c_str()), "export_native");
}

Renderer::Renderer(std::shared_ptr<PhysicsModel> model, int width, int height)
    : model_(std::move(model)), width_(width), height_(height) {
  const PhysicsModel& m = *model_;
  if (!m.has(DT_PHYSICS_CAP_RENDER) || !m.vt_.renderer_create || !m.vt_.renderer_destroy || !m.vt_.renderer_draw)
    throw Error(m.plugin_->name + " cannot render (capability render)");
  if (width <= 0 || height <= 0) throw Error("render: width and height must be positive");
  m.check(m.vt_.renderer_create(m.handle_, static_cast<uint32_t>(width), static_cast<uint32_t>(height), &handle_),
          "renderer_create");
}

Renderer::~Renderer() {
  if (handle_ != nullptr) model_->vt_.renderer_destroy(handle_);
}

void Renderer::draw(const dt_render_view& view, std::vector<unsigned char>& rgb) {
  rgb.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3);
  model_->check(model_->vt_.renderer_draw(handle_, &view, rgb.data(), rgb.size()), "renderer_draw");
}

WorldState::WorldState(std::size_t dofs, std::size_t bodies, std::size_t contact_capacity)
    : hand_qpos(dofs), hand_qvel(dofs), body_poses(7 * bodies), contacts(contact_capacity) {}

World::World(std::shared_ptr<PhysicsModel> model, dt_physics_world* handle)
    : model_(std::move(model)), vt_(&model_->vt_), handle_(handle) {}

World::~World() { vt_->world_destroy(handle_); }

void World::reset(const std::vector<double>& hand_qpos, const double* object_pose7) {
  model_->check(vt_->world_reset(handle_, hand_qpos.empty() ? nullptr : hand_qpos.data(),
                                 static_cast<uint32_t>(hand_qpos.size()), object_pose7),
                "world_reset");
}

void World::read(WorldState& s, bool with_contacts) {
  dt_state_view v{};
  v.struct_size = sizeof(v);
  v.struct_version = DT_STATE_VIEW_VERSION;
  v.hand_dof_count = static_cast<uint32_t>(s.hand_qpos.size());
  v.hand_qpos = s.hand_qpos.data();
  v.hand_qvel = s.hand_qvel.data();
  v.object_pose = s.object_pose;
  v.object_velocity = s.object_velocity;
  v.body_pose_count = static_cast<uint32_t>(s.body_poses.size() / 7);
  v.body_poses = s.body_poses.empty() ? nullptr : s.body_poses.data();
  const bool contacts = with_contacts && model_->has(DT_PHYSICS_CAP_CONTACTS) && !s.contacts.empty();
  v.contact_capacity = contacts ? static_cast<uint32_t>(s.contacts.size()) : 0;
  v.contact_stride = sizeof(dt_contact);
  v.contacts = contacts ? s.contacts.data() : nullptr;
  model_->check(vt_->read_state(handle_, &v), "read_state");
  s.contact_count = contacts ? v.contact_count : 0;
  s.time_s = v.time_s;
}

void World::save(std::vector<double>& buffer) {
  buffer.resize(model_->state_size());
  model_->check(vt_->save_state(handle_, buffer.data(), static_cast<uint32_t>(buffer.size())), "save_state");
}

void World::restore(const std::vector<double>& buffer) {
  model_->check(vt_->restore_state(handle_, buffer.data(), static_cast<uint32_t>(buffer.size())), "restore_state");
}

}  // namespace dt
