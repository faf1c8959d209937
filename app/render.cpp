// `dextrack render`: offscreen pictures of recorded rollouts and references with MuJoCo's renderer
// on OSMesa (this binary's one GL backend; MuJoCo finds OSMesaGetProcAddress in the process). The
// scene is the neutral scene exported as MJCF by the MuJoCo plugin, whatever engine made the
// rollout: only the recorded states (hand joints and object pose per frame) are drawn.
#include "render.hpp"

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>
#include <png.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/physics.hpp"
#include "core/scene_builder.hpp"

namespace fs = std::filesystem;

namespace dt {
namespace {



void write_png(const std::string& path, const std::vector<unsigned char>& rgb, int width, int height) {
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "wb"), std::fclose);
  if (!file) throw Error(path + ": cannot write");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error(path + ": PNG encoding failed");
  }
  png_init_io(png, file.get());
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = height - 1; y >= 0; --y)  // OpenGL rows run bottom-up
    png_write_row(png, const_cast<png_bytep>(rgb.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width) * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

// A MuJoCo model of the scene with an OSMesa context to draw it.
class Renderer {
 public:
  Renderer(const Experiment& e, const Scene& scene, int width, int height) : width_(width), height_(height) {
    if (e.physics->name != kRenderEngine)
      throw Error("render: draws with " + std::string(kRenderEngine) + ", the experiment uses " + e.physics->name);
    auto model = PhysicsModel::compile(e.physics, scene);
    const std::string mjcf = (fs::temp_directory_path() / ("dextrack_render_" + std::to_string(::getpid()) + ".xml")).string();
    model->export_native(mjcf);
    char error[1000] = "";
    m_ = mj_loadXML(mjcf.c_str(), nullptr, error, sizeof(error));
    fs::remove(mjcf);
    if (!m_) throw Error(std::string("render: MuJoCo could not load the exported scene: ") + error);
    d_ = mj_makeData(m_);
    ghost_ = mj_makeData(m_);
    // Colours by the neutral scene's role of each body (the plugin names bodies b<index>_<name>):
    // the hand blue, the object orange, everything else (the table) sand.
    for (int g = 0; g < m_->ngeom; ++g) {
      const char* body = mj_id2name(m_, mjOBJ_BODY, m_->geom_bodyid[g]);
      int role = -1;
      if (body && body[0] == 'b') {
        const long index = std::strtol(body + 1, nullptr, 10);
        if (index >= 0 && static_cast<std::size_t>(index) < scene.bodies.size()) role = scene.bodies[static_cast<std::size_t>(index)].role;
      }
      const float hand[4] = {0.23f, 0.36f, 0.57f, 1.0f}, object[4] = {0.85f, 0.51f, 0.17f, 1.0f},
                  other[4] = {0.80f, 0.77f, 0.70f, 1.0f};
      const float* c = role == DT_BODY_HAND ? hand : role == DT_BODY_OBJECT ? object : other;
      std::copy(c, c + 4, m_->geom_rgba + 4 * g);
      m_->geom_matid[g] = -1;  // the colour above, not a material's
    }
    // A brighter headlight than MuJoCo's default: there is no other light in the exported scene.
    for (int k = 0; k < 3; ++k) {
      m_->vis.headlight.ambient[k] = 0.45f;
      m_->vis.headlight.diffuse[k] = 0.75f;
      m_->vis.headlight.specular[k] = 0.1f;
    }
    for (std::size_t dof = 0; dof < scene.dof_count(); ++dof) {
      const int a = mj_name2id(m_, mjOBJ_ACTUATOR, ("dof" + std::to_string(dof)).c_str());
      if (a < 0) throw Error("render: the exported scene lacks actuator dof" + std::to_string(dof));
      dof_qpos_.push_back(m_->jnt_qposadr[m_->actuator_trnid[2 * a]]);
    }
    const std::string object_body = "b" + std::to_string(scene.object_body) + "_object";
    const int ob = mj_name2id(m_, mjOBJ_BODY, object_body.c_str());
    if (ob < 0) throw Error("render: the exported scene lacks body " + object_body);
    object_qpos_ = m_->jnt_qposadr[m_->body_jntadr[ob]];

    buffer_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4);
    context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
    if (!context_ || !OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width, height))
      throw Error("render: cannot create an OSMesa context");
    m_->vis.global.offwidth = width;
    m_->vis.global.offheight = height;
    mjv_defaultCamera(&camera_);
    mjv_defaultOption(&option_);
    mjv_defaultScene(&scene_);
    mjr_defaultContext(&context_gl_);
    mjv_makeScene(m_, &scene_, 4000);
    mjr_makeContext(m_, &context_gl_, mjFONTSCALE_150);
    mjr_setBuffer(mjFB_OFFSCREEN, &context_gl_);
    camera_.type = mjCAMERA_FREE;
    camera_.distance = 0.6;
    camera_.azimuth = 125;
    camera_.elevation = -28;
  }
  ~Renderer() {
    mjr_freeContext(&context_gl_);
    mjv_freeScene(&scene_);
    if (context_) OSMesaDestroyContext(context_);
    mj_deleteData(ghost_);
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // One picture: `state` solid, `ghost` (may be null) translucent green; RGB rows bottom-up.
  std::vector<unsigned char> draw(const Reference& state, std::size_t t, const Reference* ghost, const std::string& label) {
    pose(d_, state, t);
    for (int k = 0; k < 3; ++k) camera_.lookat[k] = state.object_pos[3 * t + static_cast<std::size_t>(k)];
    camera_.lookat[2] += 0.04;
    mjv_updateScene(m_, d_, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
    if (ghost) {
      pose(ghost_, *ghost, std::min(t, ghost->frames() - 1));
      const int before = scene_.ngeom;
      mjv_addGeoms(m_, ghost_, &option_, nullptr, mjCAT_DYNAMIC, &scene_);
      for (int g = before; g < scene_.ngeom; ++g) {
        const float c[4] = {0.18f, 0.75f, 0.37f, 0.35f};
        std::copy(c, c + 4, scene_.geoms[g].rgba);
      }
    }
    const mjrRect viewport = {0, 0, width_, height_};
    mjr_render(viewport, &scene_, &context_gl_);
    if (!label.empty()) mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, label.c_str(), nullptr, &context_gl_);
    std::vector<unsigned char> rgb(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3);
    mjr_readPixels(rgb.data(), nullptr, viewport, &context_gl_);
    return rgb;
  }

 private:
  void pose(mjData* d, const Reference& r, std::size_t t) {
    for (std::size_t k = 0; k < dof_qpos_.size(); ++k) d->qpos[dof_qpos_[k]] = r.qpos(t)[k];
    for (int k = 0; k < 3; ++k) d->qpos[object_qpos_ + k] = r.object_pos[3 * t + static_cast<std::size_t>(k)];
    for (int k = 0; k < 4; ++k) d->qpos[object_qpos_ + 3 + k] = r.object_quat[4 * t + static_cast<std::size_t>(k)];
    mj_kinematics(m_, d);
  }

  int width_, height_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  mjData* ghost_ = nullptr;
  std::vector<int> dof_qpos_;
  int object_qpos_ = 0;
  std::vector<unsigned char> buffer_;
  OSMesaContext context_ = nullptr;
  mjvCamera camera_;
  mjvOption option_;
  mjvScene scene_;
  mjrContext context_gl_;
};

}  // namespace

RenderOutput render_sequence(const Experiment& e, const ReferenceSet& shown_set, const Reference& shown,
                             const Reference* ghost, const RenderOptions& o) {
  const Scene scene = build_scene(e.hand, e.config.scene, shown_set.object(shown.object_id), Pose{});
  Renderer renderer(e, scene, o.width, o.height);
  RenderOutput out;
  const fs::path dir = fs::path(o.out_dir) / shown.name;
  fs::create_directories(dir);
  std::vector<std::size_t> frames = o.frames;
  const std::size_t T = shown.frames();
  if (frames.empty())
    for (std::size_t k = 0; k < 6; ++k) frames.push_back(k * (T - 1) / 5);
  for (std::size_t t : frames)
    if (t >= T) throw InputError("render: frame " + std::to_string(t) + " is past the end of '" + shown.name + "' (" + std::to_string(T) + " frames)");
  // Frames and the contact sheet: the chosen frames in a row, the reference ghosted in each.
  const std::size_t W = static_cast<std::size_t>(o.width), H = static_cast<std::size_t>(o.height);
  std::vector<unsigned char> sheet(W * frames.size() * H * 3);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::vector<unsigned char> rgb = renderer.draw(shown, frames[i], ghost, "frame " + std::to_string(frames[i]));
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%04zu.png", frames[i]);
    write_png((dir / name).string(), rgb, o.width, o.height);
    out.frames.push_back((dir / name).string());
    for (std::size_t y = 0; y < H; ++y)
      std::copy(rgb.begin() + static_cast<long>(y * W * 3), rgb.begin() + static_cast<long>((y + 1) * W * 3),
                sheet.begin() + static_cast<long>((y * W * frames.size() + i * W) * 3));
  }
  out.contact_sheet = (fs::path(o.out_dir) / (shown.name + "_contact_sheet.png")).string();
  write_png(out.contact_sheet, sheet, o.width * static_cast<int>(frames.size()), o.height);
  // The whole sequence as a video, when ffmpeg is there.
  if (o.video) {
    if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0) {
      log::write(log::Level::warning, "render", "no ffmpeg on PATH: no MP4 (apt-get install ffmpeg)");
    } else {
      out.video = (fs::path(o.out_dir) / (shown.name + ".mp4")).string();
      const std::string command = "ffmpeg -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " + std::to_string(o.width) + "x" +
                                  std::to_string(o.height) + " -r " + std::to_string(o.fps) + " -i - -vf vflip -pix_fmt yuv420p '" +
                                  out.video + "'";
      std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "w"), pclose);
      if (!pipe) throw Error("render: cannot start ffmpeg");
      for (std::size_t t = 0; t < T; ++t) {
        const std::vector<unsigned char> rgb = renderer.draw(shown, t, ghost, "");
        if (std::fwrite(rgb.data(), 1, rgb.size(), pipe.get()) != rgb.size()) throw Error("render: ffmpeg stopped reading");
      }
      if (pclose(pipe.release()) != 0) throw Error("render: ffmpeg failed writing " + out.video);
    }
  }
  return out;
}

}  // namespace dt
