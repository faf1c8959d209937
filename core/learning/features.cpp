#include "core/learning/features.hpp"

#include <chrono>
#include <cstring>
#include <limits>

#include "core/adapters/encoder.hpp"
#include "core/common/error.hpp"
#include "core/common/progress.hpp"
#include "core/data/object_features.hpp"
#include "core/scene/object_points.hpp"

namespace dt {

double chamfer_distance(const double* a, const double* b, std::size_t n) {
  auto one_way = [n](const double* p, const double* q) {
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double best = std::numeric_limits<double>::max();
      for (std::size_t j = 0; j < n; ++j) {
        const double dx = p[3 * i] - q[3 * j], dy = p[3 * i + 1] - q[3 * j + 1], dz = p[3 * i + 2] - q[3 * j + 2];
        best = std::min(best, dx * dx + dy * dy + dz * dz);
      }
      sum += best;
    }
    return sum / static_cast<double>(n);
  };
  return one_way(a, b) + one_way(b, a);
}

FeaturesReport compute_features(const Experiment& e, const ReferenceSet& refs) {
  const auto started = std::chrono::steady_clock::now();
  const FeaturesConfig& c = e.config.features;
  if (!e.encoder)
    throw ConfigError(e.config.where("features.plugin") + ": unknown encoder plugin '" + c.plugin +
                      "' (run `dextrack plugins` to see the search path)");
  if (refs.objects.empty()) throw InputError(e.config.references.path + ": no objects to encode");
  Encoder encoder(e.encoder, c.points, c.latent_dim, c.seed, c.options);
  auto clouds = [&](uint64_t seed) {
    std::vector<double> all;
    uint64_t k = 0;
    for (const auto& [id, object] : refs.objects) {
      const std::vector<double> p = sample_surface(object, c.points, seed * 7919 + k++);
      all.insert(all.end(), p.begin(), p.end());
    }
    return all;
  };
  // Fresh surface samples every `resample_every` steps: the latent must not memorise one sample.
  Progress progress("features", static_cast<long>(c.steps), "steps");
  std::size_t done = 0;
  for (uint64_t round = 1; done < c.steps; ++round) {
    const std::size_t steps = std::min<std::size_t>(c.resample_every, c.steps - done);
    encoder.train(clouds(c.seed + round), steps);
    done += steps;
    progress.update(static_cast<long>(done));
  }
  progress.finish();
  const std::vector<double> final_clouds = clouds(c.seed);
  const std::vector<double> latents = encoder.encode(final_clouds), recon = encoder.reconstruct(final_clouds);
  FeaturesReport report;
  report.objects = refs.objects.size();
  const std::size_t stride = 3 * c.points, n = report.objects;
  double pairs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    report.loss += chamfer_distance(&recon[i * stride], &final_clouds[i * stride], c.points) / static_cast<double>(n);
    for (std::size_t j = 0; j < n; ++j)
      if (i != j) {
        report.between_objects += chamfer_distance(&final_clouds[i * stride], &final_clouds[j * stride], c.points);
        pairs += 1;
      }
  }
  if (pairs > 0) report.between_objects /= pairs;
  ObjectFeatures f;
  f.encoder = e.encoder->name;
  f.latent_dim = c.latent_dim;
  std::size_t i = 0;
  for (const auto& [id, object] : refs.objects) {
    f.by_object[id] = std::vector<double>(latents.begin() + static_cast<long>(i * c.latent_dim),
                                          latents.begin() + static_cast<long>((i + 1) * c.latent_dim));
    ++i;
  }
  report.path = features_path(e.config);
  write_object_features(report.path, f);
  nlohmann::json meta;
  meta["encoder"] = e.encoder->name;
  meta["points"] = c.points;
  meta["latent_dim"] = c.latent_dim;
  meta["seed"] = c.seed;
  meta["options"] = c.options;
  write_checkpoint_bytes(report.path + ".encoder.ckpt", meta, encoder.save());
  report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return report;
}

}  // namespace dt
