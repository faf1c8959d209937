// The run report: <run_dir>/report.html, one self-contained page with the run's config, its
// metrics per split (and per noise level), training curves and per-split success plots (Chart.js,
// bundled at build time like the viewer), and links to the viewer and rendered frames when the run
// directory has them. Written at the end of `eval`, `train` and `flywheel`; reads only the files
// those write (config.yaml, metrics.json, robustness.json, train.csv).
#pragma once

#include <string>

#include "core/common/run_outputs.hpp"

namespace dt {

// Stages report.html among a command's outputs, reading the files it shows as the command sees
// them (staged over committed); returns the path it will have. Throws InputError naming a corrupt
// input file.
std::string write_report(RunOutputs& out);
// The same for a run directory as it is (`dextrack report`), committed at once.
std::string write_report(const std::string& run_dir);

}  // namespace dt
