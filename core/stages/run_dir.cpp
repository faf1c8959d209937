#include "core/stages/run_dir.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.hpp"

namespace dt {

void write_run_config(RunOutputs& out, const ExperimentConfig& config) { out.write("config.yaml", to_yaml(config)); }

void check_resumable(const std::string& run_dir, const ExperimentConfig& config, const std::vector<std::string>& free,
                     const std::string& what) {
  const std::filesystem::path path = std::filesystem::path(run_dir) / "config.yaml";
  if (!std::filesystem::exists(path)) return;
  std::ifstream in(path);
  const std::string before((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> changed;
  for (const std::string& d : config_differences(before, to_yaml(config), path.string())) {
    bool allowed = false;
    for (const std::string& f : free) allowed = allowed || d.rfind(f, 0) == 0;
    if (!allowed) changed.push_back(d);
  }
  if (changed.empty()) return;
  std::string list;
  for (std::size_t i = 0; i < changed.size() && i < 8; ++i) list += "\n  " + changed[i];
  if (changed.size() > 8) list += "\n  ... and " + std::to_string(changed.size() - 8) + " more";
  throw ConfigError(path.string() + ": " + what + " would resume a run made with other settings:" + list +
                    "\n(what it holds was made with the values on the left; give another run_dir, or remove " + run_dir +
                    " to start again)");
}

void write_run_metrics(RunOutputs& out, const EvalResult& result, const Experiment& experiment) {
  out.write("metrics.json", metrics_json(result, experiment));
  std::ostringstream table;
  print_metrics_table(result, table);
  out.write("metrics.txt", table.str());
}

}  // namespace dt
