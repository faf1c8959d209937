#include "pointnet.hpp"

#include <torch/torch.h>

#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace pointnet {
namespace {

constexpr int64_t kFormat = 0x504e41453031;  // "PNAE01"

torch::Tensor chamfer_tensor(const torch::Tensor& a, const torch::Tensor& b) {  // [B, N, 3] each
  const auto d = torch::cdist(a, b).pow(2);                                     // [B, N, M]
  return (std::get<0>(d.min(2)).mean(1) + std::get<0>(d.min(1)).mean(1)).mean();
}

torch::Tensor as_tensor(const double* p, int64_t count, int64_t points) {
  return torch::from_blob(const_cast<double*>(p), {count, points, 3}, torch::kFloat64).to(torch::kFloat32);
}

struct Net : torch::nn::Module {
  torch::nn::Sequential point_mlp{nullptr}, decoder{nullptr};
  int64_t points;
  Net(int64_t n, int64_t latent) : points(n) {
    point_mlp = register_module(
        "point_mlp", torch::nn::Sequential(torch::nn::Linear(3, 64), torch::nn::ReLU(), torch::nn::Linear(64, 128),
                                           torch::nn::ReLU(), torch::nn::Linear(128, latent)));
    decoder = register_module(
        "decoder", torch::nn::Sequential(torch::nn::Linear(latent, 256), torch::nn::ReLU(), torch::nn::Linear(256, 512),
                                         torch::nn::ReLU(), torch::nn::Linear(512, n * 3)));
  }
  torch::Tensor encode(const torch::Tensor& x) { return std::get<0>(point_mlp->forward(x).max(1)); }  // [B, latent]
  torch::Tensor decode(const torch::Tensor& z) { return decoder->forward(z).view({z.size(0), points, 3}); }
};

std::mutex& init_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

Options parse_options(const std::map<std::string, std::string>& text) {
  Options o;
  for (const auto& [key, value] : text) {
    double v = 0;
    try {
      std::size_t used = 0;
      v = std::stod(value, &used);
      if (used != value.size()) throw std::invalid_argument(value);
    } catch (const std::exception&) {
      throw std::invalid_argument("option '" + key + "': expected a number, got '" + value + "'");
    }
    if (key == "learning_rate") {
      if (!(v > 0 && v < 1)) throw std::invalid_argument("option 'learning_rate': expected a value in (0, 1)");
      o.learning_rate = v;
    } else if (key == "threads") {
      if (v < 1 || v != std::floor(v)) throw std::invalid_argument("option 'threads': expected a positive integer");
      o.threads = static_cast<int>(v);
    } else {
      throw std::invalid_argument("unknown option '" + key + "' (known: learning_rate, threads)");
    }
  }
  return o;
}

double chamfer(const double* a, const double* b, std::size_t count, std::size_t points) {
  torch::NoGradGuard no_grad;
  const auto n = static_cast<int64_t>(points), c = static_cast<int64_t>(count);
  return chamfer_tensor(as_tensor(a, c, n), as_tensor(b, c, n)).item<double>();
}

struct AutoEncoder::Impl {
  int64_t points, latent;
  std::shared_ptr<Net> net;
  std::unique_ptr<torch::optim::Adam> optimizer;
};

AutoEncoder::AutoEncoder(std::size_t points, std::size_t latent, uint64_t seed, const Options& o)
    : impl_(std::make_unique<Impl>()) {
  impl_->points = static_cast<int64_t>(points);
  impl_->latent = static_cast<int64_t>(latent);
  torch::set_num_threads(o.threads);
  {
    std::lock_guard<std::mutex> lock(init_mutex());
    torch::manual_seed(seed);
    impl_->net = std::make_shared<Net>(impl_->points, impl_->latent);
  }
  impl_->optimizer = std::make_unique<torch::optim::Adam>(impl_->net->parameters(), torch::optim::AdamOptions(o.learning_rate));
}

AutoEncoder::~AutoEncoder() = default;

double AutoEncoder::train(const double* clouds, std::size_t count, std::size_t steps) {
  const auto x = as_tensor(clouds, static_cast<int64_t>(count), impl_->points);
  double loss_value = 0;
  for (std::size_t s = 0; s < steps; ++s) {
    const auto loss = chamfer_tensor(impl_->net->decode(impl_->net->encode(x)), x);
    impl_->optimizer->zero_grad();
    loss.backward();
    impl_->optimizer->step();
    loss_value = loss.item<double>();
  }
  return loss_value;
}

void AutoEncoder::encode(const double* clouds, std::size_t count, double* latents) {
  torch::NoGradGuard no_grad;
  const auto z = impl_->net->encode(as_tensor(clouds, static_cast<int64_t>(count), impl_->points)).to(torch::kFloat64).contiguous();
  std::memcpy(latents, z.data_ptr<double>(), sizeof(double) * static_cast<std::size_t>(z.numel()));
}

void AutoEncoder::reconstruct(const double* clouds, std::size_t count, double* out) {
  torch::NoGradGuard no_grad;
  const auto x = as_tensor(clouds, static_cast<int64_t>(count), impl_->points);
  const auto y = impl_->net->decode(impl_->net->encode(x)).to(torch::kFloat64).contiguous();
  std::memcpy(out, y.data_ptr<double>(), sizeof(double) * static_cast<std::size_t>(y.numel()));
}

std::string AutoEncoder::save() const {
  torch::serialize::OutputArchive archive;
  archive.write("format", torch::tensor({kFormat}, torch::kInt64));
  archive.write("shape", torch::tensor({impl_->points, impl_->latent}, torch::kInt64));
  impl_->net->save(archive);
  torch::serialize::OutputArchive optimizer;
  impl_->optimizer->save(optimizer);
  archive.write("optimizer", optimizer);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

void AutoEncoder::load(const std::string& bytes) {
  torch::serialize::InputArchive archive;
  try {
    std::istringstream in(bytes);
    archive.load_from(in);
  } catch (const std::exception& e) {
    throw std::invalid_argument("not a pointnet_ae state (unreadable: " + std::string(e.what()).substr(0, 200) + ")");
  }
  try {
    torch::Tensor format, shape;
    archive.read("format", format);
    if (format.numel() != 1 || format.item<int64_t>() != kFormat) throw std::invalid_argument("not a pointnet_ae state");
    archive.read("shape", shape);
    if (shape.numel() != 2 || shape[0].item<int64_t>() != impl_->points || shape[1].item<int64_t>() != impl_->latent)
      throw std::invalid_argument("the state is of another points/latent size");
    impl_->net->load(archive);
    torch::serialize::InputArchive optimizer;
    archive.read("optimizer", optimizer);
    impl_->optimizer->load(optimizer);
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    throw std::invalid_argument("incomplete pointnet_ae state: " + std::string(e.what()).substr(0, 200));
  }
}

}  // namespace pointnet
