// `dextrack render`: PNG frames, a contact sheet (the chosen frames side by side, the reference
// ghosted translucent green in each) and an MP4 (with ffmpeg) of a recorded rollout or a reference
// (a human one as its keypoints and bones), drawn offscreen by a physics plugin's renderer from
// the recorded states alone.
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
  std::string camera = "follow-object";  // follow-object | follow-hand | fixed (the whole motion in view)
  double distance = 0, azimuth_deg = 125, elevation_deg = -28;  // distance 0: 0.6 m following, fitted when fixed
  bool video = true;                // an MP4 of every frame when ffmpeg is on PATH
  int fps = 60;
};

struct RenderOutput {
  std::vector<std::string> frames;
  std::string contact_sheet, video;
};

// The physics plugin that draws: `wanted` if it can render, else the first loaded one that can.
std::string render_engine(const PluginHost& host, const std::string& wanted);

const std::vector<std::string>& camera_modes();

// `experiment`'s physics plugin must have the render capability (render_engine picks one). A human
// reference (`shown.mano`) is drawn without the experiment's hand: its 21 keypoints and bones.
RenderOutput render_sequence(const Experiment& experiment, const ReferenceSet& set, const Reference& shown,
                             const Reference* ghost, const RenderOptions& options);

}  // namespace dt
