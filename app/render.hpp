// `dextrack render`: PNG frames, a contact sheet (the chosen frames side by side, the reference
// ghosted translucent green in each) and an MP4 (with ffmpeg) of a recorded rollout or a reference,
// drawn offscreen by a physics plugin's renderer from the recorded states alone.
#pragma once

#include <string>
#include <vector>

#include "core/data/reference.hpp"
#include "core/host/plugin_host.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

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

// The physics plugin that draws: `wanted` if it can render, else the first loaded one that can.
std::string render_engine(const PluginHost& host, const std::string& wanted);

// `experiment`'s physics plugin must have the render capability (render_engine picks one).
RenderOutput render_sequence(const Experiment& experiment, const ReferenceSet& set, const Reference& shown,
                             const Reference* ghost, const RenderOptions& options);

}  // namespace dt
