// A denoising diffusion model (DDPM) over small vectors, optionally conditioned, on libtorch: an
// MLP predicts the noise from the noisy example, the condition (with a mask bit: a missing
// condition is the unconditional model, as in classifier-free guidance) and a sinusoidal embedding
// of the diffusion step. Only diffusion.cpp includes torch.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

namespace diffusion {

struct Options {
  int hidden = 128;          // width of the 3 hidden layers
  int diffusion_steps = 100; // T of the noise schedule (linear betas 1e-4 .. 0.02)
  int batch = 256;           // examples per optimisation step (drawn with replacement)
  double learning_rate = 1e-3;
  int threads = 2;
};

Options parse_options(const std::map<std::string, std::string>& text);  // throws std::invalid_argument

class Model {
 public:
  Model(std::size_t dim, std::size_t condition_dim, uint64_t seed, const Options& options);
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  // conditions null: unconditional training. Returns the mean loss of the last 10% of the steps.
  double train(const double* examples, const double* conditions, std::size_t count, std::size_t steps);
  void sample(const double* conditions, std::size_t count, double* out);
  std::string save() const;
  void load(const std::string& bytes);  // throws std::invalid_argument saying why

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace diffusion
