#include "core/stages/run_dir.hpp"

#include <filesystem>
#include <sstream>

#include "core/common/atomic_file.hpp"

namespace dt {
namespace fs = std::filesystem;

void write_run_config(const std::string& run_dir, const ExperimentConfig& config) {
  write_file_atomic((fs::path(run_dir) / "config.yaml").string(), to_yaml(config));
}

void write_run_metrics(const std::string& run_dir, const EvalResult& result, const Experiment& experiment) {
  write_file_atomic((fs::path(run_dir) / "metrics.json").string(), metrics_json(result, experiment));
  std::ostringstream table;
  print_metrics_table(result, table);
  write_file_atomic((fs::path(run_dir) / "metrics.txt").string(), table.str());
}

}  // namespace dt
