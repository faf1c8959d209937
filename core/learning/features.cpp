#include "core/learning/features.hpp"

#include <chrono>
#include <cstring>
#include <limits>

#include "core/adapters/encoder.hpp"
#include "core/common/error.hpp"
#include "core/common/log.hpp"
#include "core/common/progress.hpp"
#include "core/data/checkpoint.hpp"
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

namespace {

std::vector<double> object_clouds(const ReferenceSet& refs, std::size_t points, uint64_t seed) {
  std::vector<double> all;
  uint64_t k = 0;
  for (const auto& [id, object] : refs.objects) {
    const std::vector<double> p = sample_surface(object, points, seed * 7919 + k++);
    all.insert(all.end(), p.begin(), p.end());
  }
  return all;
}

// Reconstruction and between-object Chamfer of `clouds`, and the features file of their latents.
FeaturesReport finish(const Experiment& e, const ReferenceSet& refs, Encoder& encoder, const std::vector<double>& clouds) {
  const std::vector<double> latents = encoder.encode(clouds), recon = encoder.reconstruct(clouds);
  FeaturesReport report;
  report.objects = refs.objects.size();
  const std::size_t points = encoder.points(), latent = encoder.latent_dim(), stride = 3 * points, n = report.objects;
  double pairs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    report.loss += chamfer_distance(&recon[i * stride], &clouds[i * stride], points) / static_cast<double>(n);
    for (std::size_t j = 0; j < n; ++j)
      if (i != j) {
        report.between_objects += chamfer_distance(&clouds[i * stride], &clouds[j * stride], points);
        pairs += 1;
      }
  }
  if (pairs > 0) report.between_objects /= pairs;
  ObjectFeatures f;
  f.encoder = e.encoder->name;
  f.latent_dim = latent;
  std::size_t i = 0;
  for (const auto& [id, object] : refs.objects) {
    f.by_object[id] = std::vector<double>(latents.begin() + static_cast<long>(i * latent),
                                          latents.begin() + static_cast<long>((i + 1) * latent));
    ++i;
  }
  report.path = features_path(e.config.features, e.config.references);
  write_object_features(report.path, f);
  return report;
}

void require_encoder(const Experiment& e, const ReferenceSet& refs) {
  if (!e.encoder)
    throw ConfigError(e.config.where("features.plugin") + ": unknown encoder plugin '" + e.config.features.plugin +
                      "' (run `dextrack plugins` to see the search path)");
  if (refs.objects.empty()) throw InputError(e.config.references.path + ": no objects to encode");
}

}  // namespace

FeaturesReport compute_features(const Experiment& e, const ReferenceSet& refs) {
  const auto started = std::chrono::steady_clock::now();
  const FeaturesConfig& c = e.config.features;
  require_encoder(e, refs);
  Encoder encoder(e.encoder, c.points, c.latent_dim, c.seed, c.options);
  // Fresh surface samples every `resample_every` steps: the latent must not memorise one sample.
  Progress progress("features", static_cast<long>(c.steps), "steps");
  std::size_t done = 0;
  for (uint64_t round = 1; done < c.steps; ++round) {
    const std::size_t steps = std::min<std::size_t>(c.resample_every, c.steps - done);
    encoder.train(object_clouds(refs, c.points, c.seed + round), steps);
    done += steps;
    progress.update(static_cast<long>(done));
  }
  progress.finish();
  FeaturesReport report = finish(e, refs, encoder, object_clouds(refs, c.points, c.seed));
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

FeaturesReport encode_features(const Experiment& e, const ReferenceSet& refs, const std::string& checkpoint) {
  const auto started = std::chrono::steady_clock::now();
  require_encoder(e, refs);
  std::string bytes;
  const nlohmann::json meta = read_checkpoint(checkpoint, &bytes);
  for (const char* key : {"encoder", "points", "latent_dim"})
    if (!meta.contains(key))
      throw InputError(checkpoint + ": not an encoder checkpoint (no '" + std::string(key) +
                       "'; `dextrack features` writes <features>.encoder.ckpt)");
  const std::string plugin = meta["encoder"].get<std::string>();
  if (plugin != e.encoder->name)
    throw ConfigError(checkpoint + ": holds an encoder of '" + plugin + "', the experiment's features.plugin is '" +
                      e.encoder->name + "'");
  const std::size_t points = meta["points"].get<std::size_t>(), latent = meta["latent_dim"].get<std::size_t>();
  if (latent != e.config.features.latent_dim)
    log::write(log::Level::warning, "features",
               checkpoint + ": latent_dim " + std::to_string(latent) + " (the config says " +
                   std::to_string(e.config.features.latent_dim) + "); a policy trained on these features needs the checkpoint's");
  LearnerOptions options = e.config.features.options;
  if (meta.contains("options")) options = meta["options"].get<LearnerOptions>();
  Encoder encoder(e.encoder, points, latent, e.config.features.seed, options);
  encoder.load(bytes);
  FeaturesReport report = finish(e, refs, encoder, object_clouds(refs, points, e.config.features.seed));
  report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return report;
}

}  // namespace dt
