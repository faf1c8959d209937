// Recorded run data and the browser replay viewer. `dextrack eval` records what the controller did
// (rollouts.h5: the achieved hand joints and object pose per frame, in the reference format) next
// to the references it tracked (references.h5); `dextrack view RUN_DIR` turns them into one
// self-contained HTML file (viewer/src/main.js bundled with three.js at build time). Only the
// recorded data and the hand plugin's geometry are read, so a run from any engine or machine
// views the same.
//
// The embedded JSON: {fps, table_height, runs: [{dir, controller, hand, fingertips: [names],
//   hand_bodies: [[geom]...]}], sequences: [{run, name, split, success, frames, object_geoms: [geom],
//   achieved: {bodies: T x B x 7, object: T x 7}, reference: {...}, contacts: T,
//   errors: {object_cm: T, rotation_deg: T, fingertips_mm: T x F}}]}
// with geom = {type, size: [3], pos: [3], quat: [w, x, y, z], mesh: [N x 3]} and poses
// position + quaternion (w, x, y, z). `contacts` counts the hand-object contact points the engine
// reported (recorded by eval), or, for rollouts recorded without them, the fingertips within 5 mm
// of the object's surface; `contacts_source` says which.
#pragma once

#include <string>
#include <vector>

#include "core/common/run_outputs.hpp"
#include "core/data/reference.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/evaluate.hpp"

namespace dt {

// Stages rollouts.h5 and references.h5 from a recorded evaluation.
void write_run_recording(RunOutputs& out, const EvalResult& result, const ReferenceSet& references,
                         const std::vector<const Reference*>& sequences);

struct ViewOptions {
  std::vector<std::string> sequences;  // by name; [] = the first max_sequences
  std::size_t max_sequences = 12;
};

// Stages viewer.html, from the recording as the command sees it (staged over committed); returns
// the path it will have. Throws InputError naming a missing or corrupt file.
std::string write_viewer(const Experiment& experiment, RunOutputs& out, const ViewOptions& options = {});

// Several runs (methods) in one page at `out`: each run's sequences are selectable, side by side.
struct ViewedRun {
  const Experiment* experiment;
  std::string dir;
  const RunOutputs* outputs = nullptr;  // read its files through these when set (staged ones first)
};
std::string write_viewer(const std::vector<ViewedRun>& runs, const ViewOptions& options, const std::string& out);

// A run directory's rollouts.h5 or references.h5, for the experiment's hand; InputError naming a
// missing or corrupt file.
ReferenceSet read_run_references(const std::string& path, const Experiment& experiment);

}  // namespace dt
