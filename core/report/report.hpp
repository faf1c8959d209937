// The run report: <run_dir>/report.html, one self-contained page with the run's config, its
// metrics per split (and per noise level), training curves and per-split success plots (Chart.js,
// bundled at build time like the viewer), and links to the viewer and rendered frames when the run
// directory has them. Written at the end of `eval`, `train` and `flywheel`; reads only the files
// those write (config.yaml, metrics.json, robustness.json, train.csv).
#pragma once

#include <string>

namespace dt {

// Writes <run_dir>/report.html; returns its path. Throws InputError naming a corrupt input file.
std::string write_report(const std::string& run_dir);

}  // namespace dt
