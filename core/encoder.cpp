#include "core/encoder.hpp"

#include <chrono>
#include <cstring>
#include <filesystem>
#include <limits>

#include "core/error.hpp"
#include "core/hdf5_reader.hpp"
#include "core/hdf5_writer.hpp"
#include "core/object_points.hpp"
#include "core/progress.hpp"

namespace dt {
namespace {

constexpr const char* kSchema = "dextrack.object_features";

int32_t append_bytes(void* context, const void* data, uint64_t size) {
  try {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), size);
    return 1;
  } catch (...) {
    return 0;
  }
}

}  // namespace

Encoder::Encoder(std::shared_ptr<const Plugin> plugin, std::size_t points, std::size_t latent, uint64_t seed,
                 const LearnerOptions& options)
    : plugin_(std::move(plugin)), points_(points), latent_(latent) {
  if (plugin_->kind != DT_KIND_ENCODER) throw ConfigError("plugin '" + plugin_->name + "' is not an encoder plugin");
  std::memcpy(&vt_, plugin_->vtable,
              std::min<std::size_t>(sizeof(vt_), static_cast<const dt_encoder_vtable*>(plugin_->vtable)->struct_size));
  std::vector<dt_option> list;
  for (const auto& [k, v] : options) list.push_back({k.c_str(), v.c_str()});
  dt_encoder_spec spec{};
  spec.struct_size = sizeof(spec);
  spec.struct_version = DT_ENCODER_SPEC_VERSION;
  spec.points = static_cast<uint32_t>(points);
  spec.latent_dim = static_cast<uint32_t>(latent);
  spec.seed = seed;
  spec.option_count = static_cast<uint32_t>(list.size());
  spec.options = list.data();
  check(vt_.create(&spec, &handle_), "create");
}

Encoder::~Encoder() {
  if (handle_) vt_.destroy(handle_);
}

double Encoder::train(const std::vector<double>& clouds, std::size_t steps) {
  double loss = 0;
  check(vt_.train(handle_, clouds.data(), static_cast<uint32_t>(clouds.size() / (3 * points_)), static_cast<uint32_t>(steps), &loss),
        "train");
  return loss;
}

std::vector<double> Encoder::encode(const std::vector<double>& clouds) {
  const std::size_t count = clouds.size() / (3 * points_);
  std::vector<double> out(count * latent_);
  check(vt_.encode(handle_, clouds.data(), static_cast<uint32_t>(count), out.data()), "encode");
  return out;
}

std::vector<double> Encoder::reconstruct(const std::vector<double>& clouds) {
  std::vector<double> out(clouds.size());
  check(vt_.reconstruct(handle_, clouds.data(), static_cast<uint32_t>(clouds.size() / (3 * points_)), out.data()),
        "reconstruct");
  return out;
}

std::string Encoder::save() const {
  std::string bytes;
  check(vt_.save(handle_, append_bytes, &bytes), "save");
  return bytes;
}

void Encoder::load(const std::string& bytes) { check(vt_.load(handle_, bytes.data(), bytes.size()), "load"); }

std::string features_path(const ExperimentConfig& c) {
  if (!c.features.path.empty()) return c.features.path;
  std::filesystem::path p(c.references.path);
  return (p.parent_path() / (p.stem().string() + ".features.h5")).string();
}

void write_object_features(const std::string& path, const ObjectFeatures& f) {
  using namespace hdf5;
  write_atomically(path, [&](hid_t file) {
    write_attr(file, "schema", std::string(kSchema));
    write_attr(file, "version", 1.0);
    write_attr(file, "encoder", f.encoder);
    write_attr(file, "latent_dim", static_cast<double>(f.latent_dim));
    Handle all = create_group(file, "features");
    for (const auto& [id, v] : f.by_object) write_dataset(all.get(), id.c_str(), v, {v.size()});
  });
}

ObjectFeatures read_object_features(const std::string& path) {
  using namespace hdf5;
  quiet();
  if (!std::filesystem::exists(path))
    throw InputError(path + ": no such object features file (run `dextrack features CONFIG`)");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw InputError(path + ": not an HDF5 file");
  const Reader rd(path);
  const std::string schema = rd.attr_string(file.get(), "schema", "/");
  if (schema != kSchema) rd.fail("/", "schema is '" + schema + "', expected '" + kSchema + "'");
  ObjectFeatures f;
  f.encoder = rd.attr_string(file.get(), "encoder", "/");
  f.latent_dim = static_cast<std::size_t>(rd.attr_double(file.get(), "latent_dim", "/"));
  if (H5Lexists(file.get(), "features", H5P_DEFAULT) <= 0) rd.fail("/", "missing group 'features'");
  Handle all(H5Gopen2(file.get(), "features", H5P_DEFAULT), H5Gclose);
  for (const std::string& id : rd.children(all.get())) {
    hsize_t rows = 0;
    f.by_object[id] = rd.dataset(all.get(), id.c_str(), {}, rows, "features/" + id);
    if (rows != f.latent_dim)
      rd.fail("features/" + id, std::to_string(rows) + " values, latent_dim is " + std::to_string(f.latent_dim));
  }
  return f;
}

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
