// `dextrack render`: offscreen pictures of recorded rollouts and references, drawn by a physics
// plugin with the render capability (MuJoCo's), whatever engine made the rollout: only the
// recorded states (hand joints and object pose per frame) are drawn.
#include "render.hpp"

#include <png.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "core/adapters/physics.hpp"
#include "core/common/error.hpp"
#include "core/common/log.hpp"
#include "core/common/pose.hpp"
#include "core/scene/scene_builder.hpp"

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
  for (int y = 0; y < height; ++y)
    png_write_row(png, const_cast<png_bytep>(rgb.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width) * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

// Our keypoint order's bones: wrist -> each finger's first joint, then along the finger.
std::vector<uint32_t> human_bones() {
  std::vector<uint32_t> out;
  for (uint32_t j = 0; j < 20; ++j) {
    out.push_back(j % 4 == 0 ? 0 : j);
    out.push_back(j + 1);
  }
  return out;
}

// Draws frames of a sequence with the physics plugin's renderer: the recorded configuration
// solid (or a human reference's keypoints and bones), the reference (when given) as a ghost.
class SequenceDrawer {
 public:
  SequenceDrawer(const Experiment& e, const Scene& scene, const RenderOptions& o, const Reference& shown)
      : renderer_(PhysicsModel::compile(e.physics, scene), o.width, o.height),
        options_(o),
        rest_(scene.hand_initial_qpos),
        bones_(human_bones()) {
    // A fixed camera looks at the middle of everything the sequence moves through.
    Eigen::Vector3d low = Eigen::Vector3d::Constant(1e9), high = -low;
    for (std::size_t t = 0; t < shown.frames(); ++t) {
      const Eigen::Vector3d hand = hand_centre(shown, t);
      for (const Eigen::Vector3d& p : {scene.object_body >= 0 ? Eigen::Vector3d(shown.object_pos.data() + 3 * t) : hand, hand})
        low = low.cwiseMin(p), high = high.cwiseMax(p);
    }
    fixed_lookat_ = 0.5 * (low + high);
    fixed_distance_ = std::max(0.6, 1.6 * (high - low).norm());
  }

  const std::vector<unsigned char>& draw(const Reference& state, std::size_t t, const Reference* ghost, const std::string& label) {
    dt_render_view v{};
    v.struct_size = sizeof(v);
    v.struct_version = DT_RENDER_VIEW_VERSION;
    const bool human = state.dofs == 0;
    v.hand_dof_count = static_cast<uint32_t>(rest_.size());
    v.hand_qpos = human ? rest_.data() : state.qpos(t);
    if (human) {
      v.flags = DT_RENDER_HIDE_HAND;
      v.marker_count = 21;
      v.markers = state.mano.data() + 63 * t;
      v.segment_count = static_cast<uint32_t>(bones_.size() / 2);
      v.segments = bones_.data();
    }
    pose_to7(state.object_pose(t), object_);
    v.object_pose = object_;
    if (ghost && ghost->dofs == rest_.size()) {
      const std::size_t g = std::min(t, ghost->frames() - 1);
      v.ghost_hand_qpos = ghost->qpos(g);
      pose_to7(ghost->object_pose(g), ghost_object_);
      v.ghost_object_pose = ghost_object_;
    }
    Eigen::Vector3d lookat = options_.camera == "fixed"         ? fixed_lookat_
                             : options_.camera == "follow-hand" ? hand_centre(state, t)
                                                                : Eigen::Vector3d(state.object_pos.data() + 3 * t);
    if (options_.camera == "follow-object") lookat.z() += 0.04;
    for (int k = 0; k < 3; ++k) v.lookat[k] = lookat[k];
    v.distance = options_.distance > 0 ? options_.distance : options_.camera == "fixed" ? fixed_distance_ : 0.6;
    v.azimuth_deg = options_.azimuth_deg;
    v.elevation_deg = options_.elevation_deg;
    v.label = label.c_str();
    renderer_.draw(v, rgb_);
    return rgb_;
  }

 private:
  // The palm frame's position (the wrist translation DoF), or a human hand's keypoint centroid.
  static Eigen::Vector3d hand_centre(const Reference& r, std::size_t t) {
    if (r.dofs >= 3) return Eigen::Vector3d(r.qpos(t));
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int j = 0; j < 21; ++j) c += Eigen::Vector3d(r.mano.data() + 63 * t + 3 * j);
    return c / 21.0;
  }

  Renderer renderer_;
  RenderOptions options_;
  std::vector<double> rest_;
  std::vector<uint32_t> bones_;
  Eigen::Vector3d fixed_lookat_;
  double fixed_distance_ = 0.6;
  double object_[7], ghost_object_[7];
  std::vector<unsigned char> rgb_;
};

}  // namespace

const std::vector<std::string>& camera_modes() {
  static const std::vector<std::string> m = {"follow-object", "follow-hand", "fixed"};
  return m;
}

std::string render_engine(const PluginHost& host, const std::string& wanted) {
  const auto can_render = [](const Plugin& p) { return p.kind == DT_KIND_PHYSICS && p.has(DT_PHYSICS_CAP_RENDER); };
  if (const auto p = host.find(wanted); p && can_render(*p)) return wanted;
  for (const auto& p : host.probe().plugins)  // what every library declares, loading none here
    if (can_render(*p)) {
      log::write(log::Level::info, "render", wanted + " cannot render: drawn by " + p->name);
      return p->name;
    }
  throw ConfigError("render: no physics plugin with the render capability was found (`dextrack plugins` lists each "
                    "plugin's capabilities); the MuJoCo plugin has it");
}

RenderOutput render_sequence(const Experiment& e, const ReferenceSet& shown_set, const Reference& shown,
                             const Reference* ghost, const RenderOptions& o) {
  if (std::find(camera_modes().begin(), camera_modes().end(), o.camera) == camera_modes().end())
    throw ConfigError("render: --camera '" + o.camera + "': expected follow-object, follow-hand or fixed");
  if (shown.dofs == 0 && shown.mano.size() != 63 * shown.frames())
    throw InputError("render: '" + shown.name + "' has neither hand joints nor human keypoints");
  const ObjectModel& object = shown_set.object(shown.object_id);
  const Scene scene = build_scene(e.hand, e.config.scene, object, Pose{});
  RenderOptions options = o;
  if (object.none() && options.camera == "follow-object") options.camera = "follow-hand";  // nothing else to follow
  SequenceDrawer renderer(e, scene, options, shown);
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
    const std::vector<unsigned char>& rgb = renderer.draw(shown, frames[i], ghost, "frame " + std::to_string(frames[i]));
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
                                  std::to_string(o.height) + " -r " + std::to_string(o.fps) + " -i - -pix_fmt yuv420p '" +
                                  out.video + "'";
      std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "w"), pclose);
      if (!pipe) throw Error("render: cannot start ffmpeg");
      for (std::size_t t = 0; t < T; ++t) {
        const std::vector<unsigned char>& rgb = renderer.draw(shown, t, ghost, "");
        if (std::fwrite(rgb.data(), 1, rgb.size(), pipe.get()) != rgb.size()) throw Error("render: ffmpeg stopped reading");
      }
      if (pclose(pipe.release()) != 0) throw Error("render: ffmpeg failed writing " + out.video);
    }
  }
  return out;
}

}  // namespace dt
