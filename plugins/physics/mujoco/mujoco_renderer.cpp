// The MuJoCo plugin's offscreen renderer (DT_PHYSICS_CAP_RENDER): MuJoCo's own renderer on an
// OSMesa context, the one GL backend of this plugin. It draws configurations, not a world's
// state, so recorded rollouts of any engine can be shown.
#include <GL/osmesa.h>
#include <dlfcn.h>

#include <dextrack/physics_sdk.hpp>

#include <algorithm>
#include <cstring>

#include "mujoco_model.hpp"

struct dt_physics_renderer {
  const dt_physics_model* model = nullptr;
  mjModel* m = nullptr;  // a copy, recoloured: the simulation's model is shared by its worlds
  mjData* d = nullptr;
  mjData* ghost = nullptr;
  int width = 0, height = 0;
  std::vector<unsigned char> buffer, rgb;  // the GL frame (RGBA) and its RGB rows bottom-up
  std::vector<float> depth;                // per pixel: 1 where nothing was drawn (the sky)
  OSMesaContext context = nullptr;
  mjvCamera camera;
  mjvOption option;
  mjvScene scene;
  mjrContext gl;
  bool gl_made = false;

  ~dt_physics_renderer() {
    if (gl_made) {
      OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, width, height);
      mjr_freeContext(&gl);
      mjv_freeScene(&scene);
    }
    if (context) OSMesaDestroyContext(context);
    if (ghost) mj_deleteData(ghost);
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

namespace dt::mujoco {
namespace {

using dt::sdk::Error;

void pose(const dt_physics_renderer& r, mjData* d, const double* hand_qpos, const double* object_pose) {
  const dt_physics_model& model = *r.model;
  for (std::size_t k = 0; k < model.dofs.size(); ++k) d->qpos[model.dofs[k].qpos] = hand_qpos[k];
  if (model.object_qpos >= 0) std::memcpy(d->qpos + model.object_qpos, object_pose, 7 * sizeof(double));
  mj_kinematics(r.m, d);
}

// MuJoCo's GL loader looks OSMesaGetProcAddress up in the process's global scope, but the host
// loads plugins (and so the OSMesa this one brought in) RTLD_LOCAL: make OSMesa global first.
void make_osmesa_global() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&OSMesaGetProcAddress), &info) == 0 || info.dli_fname == nullptr)
    throw Error(DT_ERROR_ENGINE, "cannot find the OSMesa library this plugin was linked with");
  if (dlopen(info.dli_fname, RTLD_NOW | RTLD_GLOBAL | RTLD_NOLOAD) == nullptr)
    throw Error(DT_ERROR_ENGINE, std::string("cannot make OSMesa visible to MuJoCo's GL loader: ") + dlerror());
}

void make_gl(void* context) {
  dt_physics_renderer& r = *static_cast<dt_physics_renderer*>(context);
  mjv_makeScene(r.m, &r.scene, 4000);
  mjr_makeContext(r.m, &r.gl, mjFONTSCALE_150);
  mjr_setBuffer(mjFB_OFFSCREEN, &r.gl);
}

struct Draw {
  dt_physics_renderer* r;
  const dt_render_view* view;
};

bool is_hand_geom(const dt_physics_renderer& r, const mjvGeom& g) {
  if (g.objtype != mjOBJ_GEOM || g.objid < 0 || g.objid >= r.m->ngeom) return false;
  const int body = r.model->scene_body_of[static_cast<std::size_t>(r.m->geom_bodyid[g.objid])];
  return body >= 0 && r.model->body_role[static_cast<std::size_t>(body)] == DT_BODY_HAND;
}

// Markers (spheres) and the segments between them (capsules), in the view's order, while the
// scene has room.
void add_markers(dt_physics_renderer& r, const dt_render_view& v) {
  const float marker[4] = {0.78f, 0.20f, 0.22f, 1.0f}, bone[4] = {0.93f, 0.80f, 0.66f, 1.0f};
  const mjtNum size[3] = {0.007, 0, 0}, zero[3] = {0, 0, 0};
  for (uint32_t i = 0; i < v.marker_count && r.scene.ngeom < r.scene.maxgeom; ++i)
    mjv_initGeom(&r.scene.geoms[r.scene.ngeom++], mjGEOM_SPHERE, size, v.markers + 3 * i, nullptr, marker);
  for (uint32_t i = 0; i < v.segment_count && r.scene.ngeom < r.scene.maxgeom; ++i) {
    const double* a = v.markers + 3 * v.segments[2 * i];
    const double* b = v.markers + 3 * v.segments[2 * i + 1];
    mjvGeom& g = r.scene.geoms[r.scene.ngeom++];
    mjv_initGeom(&g, mjGEOM_CAPSULE, zero, zero, nullptr, bone);
    mjv_makeConnector(&g, mjGEOM_CAPSULE, 0.004, a[0], a[1], a[2], b[0], b[1], b[2]);
  }
}

void draw(void* context) {
  const Draw& job = *static_cast<Draw*>(context);
  dt_physics_renderer& r = *job.r;
  const dt_render_view& v = *job.view;
  mjv_updateScene(r.m, r.d, &r.option, nullptr, &r.camera, mjCAT_ALL, &r.scene);
  if (v.flags & DT_RENDER_HIDE_HAND) {
    int kept = 0;
    for (int g = 0; g < r.scene.ngeom; ++g)
      if (!is_hand_geom(r, r.scene.geoms[g])) r.scene.geoms[kept++] = r.scene.geoms[g];
    r.scene.ngeom = kept;
  }
  if (v.ghost_hand_qpos) {
    const int before = r.scene.ngeom;
    mjv_addGeoms(r.m, r.ghost, &r.option, nullptr, mjCAT_DYNAMIC, &r.scene);
    for (int g = before; g < r.scene.ngeom; ++g) {
      const float c[4] = {0.18f, 0.75f, 0.37f, 0.35f};
      std::copy(c, c + 4, r.scene.geoms[g].rgba);
    }
  }
  add_markers(r, v);
  const mjrRect viewport = {0, 0, r.width, r.height};
  mjr_render(viewport, &r.scene, &r.gl);
  if (v.label && v.label[0]) mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, v.label, nullptr, &r.gl);
  mjr_readPixels(r.rgb.data(), r.depth.data(), viewport, &r.gl);
  // A lit sky where nothing was drawn: pale near the horizon, blue overhead (rows run bottom-up).
  for (int y = 0; y < r.height; ++y) {
    const float up = static_cast<float>(y) / static_cast<float>(r.height - 1);
    const unsigned char sky[3] = {static_cast<unsigned char>(225 - 95 * up), static_cast<unsigned char>(234 - 70 * up),
                                  static_cast<unsigned char>(242 - 22 * up)};
    for (int x = 0; x < r.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(r.width) + static_cast<std::size_t>(x);
      if (r.depth[i] >= 1.0f) std::copy(sky, sky + 3, r.rgb.begin() + static_cast<long>(3 * i));
    }
  }
}

}  // namespace

dt_status renderer_create(dt_physics_model* model, uint32_t width, uint32_t height, dt_physics_renderer** out) {
  return dt::sdk::guard([&] {
    dt::sdk::require_ptr(model, "model");
    dt::sdk::require_ptr(out, "out");
    if (width < 16 || height < 16 || width > 8192 || height > 8192)
      throw Error(DT_ERROR_INVALID_ARGUMENT, "renderer size " + std::to_string(width) + "x" + std::to_string(height) +
                                                 ": expected 16..8192 pixels each way");
    auto r = std::make_unique<dt_physics_renderer>();
    r->model = model;
    r->width = static_cast<int>(width);
    r->height = static_cast<int>(height);
    r->m = mj_copyModel(nullptr, model->m.get());
    r->d = mj_makeData(r->m);
    r->ghost = mj_makeData(r->m);
    if (!r->m || !r->d || !r->ghost) throw Error(DT_ERROR_OUT_OF_MEMORY, "could not copy the model for rendering");
    // Colours by the role of each geom's body: the hand blue, the object orange, the rest sand.
    for (int g = 0; g < r->m->ngeom; ++g) {
      const int body = model->scene_body_of[static_cast<std::size_t>(r->m->geom_bodyid[g])];
      const int role = body >= 0 ? model->body_role[static_cast<std::size_t>(body)] : -1;
      const float hand[4] = {0.23f, 0.36f, 0.57f, 1.0f}, object[4] = {0.85f, 0.51f, 0.17f, 1.0f},
                  other[4] = {0.80f, 0.77f, 0.70f, 1.0f};
      const float* c = role == DT_BODY_HAND ? hand : role == DT_BODY_OBJECT ? object : other;
      std::copy(c, c + 4, r->m->geom_rgba + 4 * g);
      r->m->geom_matid[g] = -1;  // the colour above, not a material's
    }
    // A brighter headlight than MuJoCo's default: the scene has no other light.
    for (int k = 0; k < 3; ++k) {
      r->m->vis.headlight.ambient[k] = 0.45f;
      r->m->vis.headlight.diffuse[k] = 0.75f;
      r->m->vis.headlight.specular[k] = 0.1f;
    }
    // MuJoCo's near plane is a share of the model's extent, which the floor plane makes metres:
    // keep it at 1 cm, or a camera half a metre away clips the hand it looks at.
    if (r->m->stat.extent > 0) r->m->vis.map.znear = static_cast<float>(0.01 / r->m->stat.extent);
    r->m->vis.global.offwidth = r->width;
    r->m->vis.global.offheight = r->height;
    r->buffer.resize(static_cast<std::size_t>(width) * height * 4);
    r->rgb.resize(static_cast<std::size_t>(width) * height * 3);
    r->depth.resize(static_cast<std::size_t>(width) * height);
    make_osmesa_global();
    r->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
    if (!r->context || !OSMesaMakeCurrent(r->context, r->buffer.data(), GL_UNSIGNED_BYTE, r->width, r->height))
      throw Error(DT_ERROR_ENGINE, "cannot create an OSMesa context");
    mjv_defaultCamera(&r->camera);
    mjv_defaultOption(&r->option);
    mjv_defaultScene(&r->scene);
    mjr_defaultContext(&r->gl);
    r->camera.type = mjCAMERA_FREE;
    std::string error;
    r->gl_made = true;  // freeing a default scene and context is safe
    if (!guarded(make_gl, r.get(), error)) throw Error(DT_ERROR_ENGINE, "MuJoCo's renderer: " + error);
    *out = r.release();
  });
}

void renderer_destroy(dt_physics_renderer* renderer) { delete renderer; }

dt_status renderer_draw(dt_physics_renderer* renderer, const dt_render_view* view_in, uint8_t* rgb, uint64_t size) {
  return dt::sdk::guard([&] {
    dt_physics_renderer& r = *dt::sdk::require_ptr(renderer, "renderer");
    const dt_render_view v = dt::sdk::read_struct(dt::sdk::require_ptr(view_in, "view"));
    dt::sdk::require_ptr(rgb, "rgb");
    if (size != r.rgb.size())
      throw Error(DT_ERROR_INVALID_ARGUMENT, "rgb buffer of " + std::to_string(size) + " bytes, expected " +
                                                 std::to_string(r.rgb.size()) + " (width x height x 3)");
    if (v.hand_dof_count != r.model->dofs.size())
      throw Error(DT_ERROR_INVALID_ARGUMENT, "view has " + std::to_string(v.hand_dof_count) + " hand DoF, the scene " +
                                                 std::to_string(r.model->dofs.size()));
    if (v.marker_count > 0) dt::sdk::require_ptr(v.markers, "view.markers");
    if (v.segment_count > 0) dt::sdk::require_ptr(v.segments, "view.segments");
    for (uint32_t i = 0; i < 2 * v.segment_count; ++i)
      if (v.segments[i] >= v.marker_count)
        throw Error(DT_ERROR_INVALID_ARGUMENT, "view.segments[" + std::to_string(i) + "] = " + std::to_string(v.segments[i]) +
                                                   ": expected a marker index below " + std::to_string(v.marker_count));
    pose(r, r.d, dt::sdk::require_ptr(v.hand_qpos, "view.hand_qpos"), dt::sdk::require_ptr(v.object_pose, "view.object_pose"));
    if (v.ghost_hand_qpos) pose(r, r.ghost, v.ghost_hand_qpos, dt::sdk::require_ptr(v.ghost_object_pose, "view.ghost_object_pose"));
    for (int k = 0; k < 3; ++k) r.camera.lookat[k] = v.lookat[k];
    r.camera.distance = v.distance;
    r.camera.azimuth = v.azimuth_deg;
    r.camera.elevation = v.elevation_deg;
    if (!OSMesaMakeCurrent(r.context, r.buffer.data(), GL_UNSIGNED_BYTE, r.width, r.height))
      throw Error(DT_ERROR_ENGINE, "cannot make the OSMesa context current");
    Draw job{&r, &v};
    std::string error;
    if (!guarded(draw, &job, error)) throw Error(DT_ERROR_ENGINE, "MuJoCo's renderer: " + error);
    const std::size_t row = static_cast<std::size_t>(r.width) * 3;
    for (int y = 0; y < r.height; ++y)  // GL rows run bottom-up; the view's from the top
      std::memcpy(rgb + static_cast<std::size_t>(y) * row, r.rgb.data() + static_cast<std::size_t>(r.height - 1 - y) * row, row);
  });
}

}  // namespace dt::mujoco
