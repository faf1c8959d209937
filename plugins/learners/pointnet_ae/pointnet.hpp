// A PointNet autoencoder on libtorch: a shared per-point MLP (3 -> 64 -> 128 -> latent) max-pooled
// into the latent, and an MLP decoder (latent -> 256 -> 512 -> points x 3), trained with the
// symmetric Chamfer distance. Only pointnet.cpp includes torch.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

namespace pointnet {

struct Options {
  double learning_rate = 1e-3;
  int threads = 2;
};

Options parse_options(const std::map<std::string, std::string>& text);  // throws std::invalid_argument

// Mean over clouds of the symmetric Chamfer distance (mean squared nearest-neighbour distance,
// both ways) between a[i] and b[i]; count x points x 3 each.
double chamfer(const double* a, const double* b, std::size_t count, std::size_t points);

class AutoEncoder {
 public:
  AutoEncoder(std::size_t points, std::size_t latent, uint64_t seed, const Options& options);
  ~AutoEncoder();
  AutoEncoder(const AutoEncoder&) = delete;
  AutoEncoder& operator=(const AutoEncoder&) = delete;

  double train(const double* clouds, std::size_t count, std::size_t steps);
  void encode(const double* clouds, std::size_t count, double* latents);
  void reconstruct(const double* clouds, std::size_t count, double* out);
  std::string save() const;
  void load(const std::string& bytes);  // throws std::invalid_argument saying why

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pointnet
