// Retargeting speed and quality: the synthetic human hand's motions (core/human_source.hpp) on a
// small generated benchmark, retargeted to every hand plugin on one core. Prints, per hand, the
// median keypoint residual per finger (mm), the deepest penetration, and frames per second with
// and without the penetration term (the baseline, same run), against the goal of 200 frames/s.
//
//   bench_retarget [config.yaml] [sequences]
#include <algorithm>
#include <cstdio>
#include <map>

#include "core/config/config.hpp"
#include "core/references/human_source.hpp"
#include "core/references/reference_generator.hpp"
#include "core/references/retarget.hpp"
#include "core/setup/experiment.hpp"

int main(int argc, char** argv) {
  const std::string config_path = argc > 1 ? argv[1] : "configs/quickstart.yaml";
  const unsigned sequences = argc > 2 ? static_cast<unsigned>(std::stoi(argv[2])) : 8;
  dt::PluginHost host;
  const dt::ExperimentConfig base = dt::load_config(config_path);
  host.load_from(dt::plugin_search_path(base.plugins, base.source));
  static const char* const fingers[] = {"thumb", "index", "middle", "ring", "pinky"};
  std::printf("%-24s %6s %6s", "hand", "frames", "scale");
  for (const char* f : fingers) std::printf(" %7s", f);
  std::printf(" %8s %10s %10s %6s %8s %8s\n", "pen(mm)", "frames/s", "no pen", "ratio", "iter/fr", "eval/fr");
  for (const std::string& hand : host.names_of_kind(DT_KIND_HAND)) {
    dt::ExperimentConfig config = dt::load_config(config_path);
    config.plugins.hand = hand;
    config.generate.train = 0;
    config.generate.s0 = config.generate.s2 = sequences / 2;
    config.generate.s1 = config.generate.s3 = 0;
    const dt::Experiment e = dt::prepare_experiment(config, host);
    const dt::ReferenceSet human = dt::human_references(e, dt::generate_benchmark(e));
    dt::RetargetOptions options = dt::retarget_options(config.retarget);
    options.scale = 0;
    std::vector<dt::RetargetReport> with, without;
    dt::retarget_references(e, human, options, &with);
    options.penetration = 0;
    dt::retarget_references(e, human, options, &without);
    std::map<int, std::vector<double>> residuals;  // finger (0 wrist, 1 thumb .. 5 pinky) -> per sequence
    std::size_t frames = 0;
    double seconds = 0, seconds_without = 0, penetration = 0, scale = 0;
    std::size_t iterations = 0, evaluations = 0;
    for (std::size_t i = 0; i < with.size(); ++i) {
      for (const auto& [k, v] : with[i].median_residual) residuals[k == 0 ? 0 : 1 + (k - 1) / 4].push_back(v);
      frames += with[i].frames;
      seconds += with[i].seconds;
      seconds_without += without[i].seconds;
      iterations += with[i].iterations;
      evaluations += with[i].evaluations;
      penetration = std::max(penetration, with[i].max_penetration);
      scale = with[i].scale;
    }
    std::printf("%-24s %6zu %6.2f", hand.c_str(), frames, scale);
    for (int f = 1; f <= 5; ++f) {
      std::vector<double>& v = residuals[f];
      if (v.empty()) {
        std::printf(" %7s", "-");
        continue;
      }
      std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
      std::printf(" %7.1f", 1000 * v[v.size() / 2]);
    }
    std::printf(" %8.1f %10.0f %10.0f %6.2f %8.1f %8.1f\n", 1000 * penetration, frames / seconds, frames / seconds_without,
                frames / seconds / 200.0, static_cast<double>(iterations) / static_cast<double>(frames),
                static_cast<double>(evaluations) / static_cast<double>(frames));
  }
  std::printf("residuals: medians over sequences of each keypoint's per-sequence median, per finger (mm); "
              "ratio: frames/s over the goal of 200; iter/fr, eval/fr: the solver's iterations and cost evaluations per frame\n");
  return 0;
}
