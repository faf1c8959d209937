#include "core/stages/run_dir.hpp"

#include <sstream>

namespace dt {

void write_run_config(RunOutputs& out, const ExperimentConfig& config) { out.write("config.yaml", to_yaml(config)); }

void write_run_metrics(RunOutputs& out, const EvalResult& result, const Experiment& experiment) {
  out.write("metrics.json", metrics_json(result, experiment));
  std::ostringstream table;
  print_metrics_table(result, table);
  out.write("metrics.txt", table.str());
}

}  // namespace dt
