// `dextrack render`: PNG frames, a contact sheet (the chosen frames side by side, the reference
// ghosted translucent green in each) and an MP4 (with ffmpeg) of a recorded rollout or a reference,
// drawn offscreen by MuJoCo on OSMesa from the recorded states alone.
#pragma once

#include <string>
#include <vector>

#include "core/experiment.hpp"
#include "core/reference.hpp"

namespace dt {

inline constexpr const char* kRenderEngine = "dextrack.physics.mujoco";  // the renderer is MuJoCo's

struct RenderOptions {
  std::string out_dir;
  std::vector<std::size_t> frames;  // [] = 6 evenly spaced
  int width = 480, height = 360;
  bool video = true;                // an MP4 of every frame when ffmpeg is on PATH
  int fps = 60;
};

struct RenderOutput {
  std::vector<std::string> frames;
  std::string contact_sheet, video;
};

// `experiment` must use the MuJoCo physics plugin (its MJCF export is what is drawn).
RenderOutput render_sequence(const Experiment& experiment, const ReferenceSet& set, const Reference& shown,
                             const Reference* ghost, const RenderOptions& options);

}  // namespace dt
