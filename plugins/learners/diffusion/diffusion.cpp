#include "diffusion.hpp"

#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace diffusion {
namespace {

constexpr int64_t kFormat = 0x444946463031;  // "DIFF01"
constexpr int64_t kTimeEmbedding = 16;

std::mutex& init_mutex() {
  static std::mutex m;
  return m;
}

struct Net : torch::nn::Module {
  torch::nn::Sequential mlp{nullptr};
  Net(int64_t dim, int64_t condition_dim, int64_t hidden) {
    mlp = register_module("mlp", torch::nn::Sequential(
                                     torch::nn::Linear(dim + condition_dim + 1 + kTimeEmbedding, hidden), torch::nn::SiLU(),
                                     torch::nn::Linear(hidden, hidden), torch::nn::SiLU(), torch::nn::Linear(hidden, hidden),
                                     torch::nn::SiLU(), torch::nn::Linear(hidden, dim)));
  }
};

torch::Tensor time_embedding(const torch::Tensor& t, int64_t steps) {  // t: [B] integer steps
  const auto half = kTimeEmbedding / 2;
  const auto freq = torch::exp(-std::log(1000.0) * torch::arange(half, torch::kFloat32) / half);
  const auto angle = (t.to(torch::kFloat32) / static_cast<double>(steps)).unsqueeze(1) * 100.0 * freq.unsqueeze(0);
  return torch::cat({torch::sin(angle), torch::cos(angle)}, 1);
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
    const auto integer = [&](int lo, int hi) {
      if (v < lo || v > hi || v != std::floor(v))
        throw std::invalid_argument("option '" + key + "': expected an integer in [" + std::to_string(lo) + ", " +
                                    std::to_string(hi) + "]");
      return static_cast<int>(v);
    };
    if (key == "hidden") o.hidden = integer(4, 4096);
    else if (key == "diffusion_steps") o.diffusion_steps = integer(2, 10000);
    else if (key == "batch") o.batch = integer(1, 1 << 20);
    else if (key == "threads") o.threads = integer(1, 256);
    else if (key == "learning_rate") {
      if (!(v > 0 && v < 1)) throw std::invalid_argument("option 'learning_rate': expected a value in (0, 1)");
      o.learning_rate = v;
    } else {
      throw std::invalid_argument("unknown option '" + key + "' (known: hidden, diffusion_steps, batch, learning_rate, threads)");
    }
  }
  return o;
}

struct Model::Impl {
  int64_t dim, condition_dim;
  Options options;
  std::shared_ptr<Net> net;
  std::unique_ptr<torch::optim::Adam> optimizer;
  torch::Tensor betas, alphas, alpha_bars;
  at::Generator generator;

  torch::Tensor predict(const torch::Tensor& x, const torch::Tensor& c, const torch::Tensor& mask, const torch::Tensor& t) {
    return net->mlp->forward(torch::cat({x, c, mask, time_embedding(t, options.diffusion_steps)}, 1));
  }
  torch::Tensor conditions(const double* p, int64_t count) const {
    if (p == nullptr || condition_dim == 0) return torch::zeros({count, condition_dim});
    return torch::from_blob(const_cast<double*>(p), {count, condition_dim}, torch::kFloat64).to(torch::kFloat32);
  }
};

Model::Model(std::size_t dim, std::size_t condition_dim, uint64_t seed, const Options& o) : impl_(std::make_unique<Impl>()) {
  if (dim == 0) throw std::invalid_argument("dim must be positive");
  impl_->dim = static_cast<int64_t>(dim);
  impl_->condition_dim = static_cast<int64_t>(condition_dim);
  impl_->options = o;
  torch::set_num_threads(o.threads);
  {
    std::lock_guard<std::mutex> lock(init_mutex());
    torch::manual_seed(seed);
    impl_->net = std::make_shared<Net>(impl_->dim, impl_->condition_dim, o.hidden);
  }
  impl_->optimizer = std::make_unique<torch::optim::Adam>(impl_->net->parameters(), torch::optim::AdamOptions(o.learning_rate));
  impl_->betas = torch::linspace(1e-4, 0.02, o.diffusion_steps);
  impl_->alphas = 1 - impl_->betas;
  impl_->alpha_bars = torch::cumprod(impl_->alphas, 0);
  impl_->generator = at::detail::createCPUGenerator(seed);
}

Model::~Model() = default;

double Model::train(const double* examples, const double* conditions, std::size_t count, std::size_t steps) {
  Impl& m = *impl_;
  if (count == 0) throw std::invalid_argument("no examples");
  const auto n = static_cast<int64_t>(count);
  const auto x0_all = torch::from_blob(const_cast<double*>(examples), {n, m.dim}, torch::kFloat64).to(torch::kFloat32);
  const auto c_all = m.conditions(conditions, n);
  const bool conditional = conditions != nullptr && m.condition_dim > 0;
  double tail = 0;
  std::size_t tail_n = 0;
  for (std::size_t s = 0; s < steps; ++s) {
    const auto idx = torch::randint(n, {m.options.batch}, m.generator, torch::kInt64);
    const auto x0 = x0_all.index_select(0, idx);
    auto c = c_all.index_select(0, idx);
    auto mask = torch::full({m.options.batch, 1}, conditional ? 1.0f : 0.0f);
    if (conditional) {  // keep the unconditional model alive: drop the condition 10% of the time
      const auto keep = (torch::rand({m.options.batch, 1}, m.generator) > 0.1).to(torch::kFloat32);
      c = c * keep;
      mask = mask * keep;
    }
    const auto t = torch::randint(m.options.diffusion_steps, {m.options.batch}, m.generator, torch::kInt64);
    const auto noise = torch::randn({m.options.batch, m.dim}, m.generator);
    const auto ab = m.alpha_bars.index_select(0, t).unsqueeze(1);
    const auto xt = torch::sqrt(ab) * x0 + torch::sqrt(1 - ab) * noise;
    const auto loss = torch::mse_loss(m.predict(xt, c, mask, t), noise);
    m.optimizer->zero_grad();
    loss.backward();
    m.optimizer->step();
    if (s >= steps - std::max<std::size_t>(1, steps / 10)) tail += loss.item<double>(), ++tail_n;
  }
  return tail_n ? tail / static_cast<double>(tail_n) : 0.0;
}

void Model::sample(const double* conditions, std::size_t count, double* out) {
  Impl& m = *impl_;
  torch::NoGradGuard no_grad;
  const auto n = static_cast<int64_t>(count);
  const auto c = m.conditions(conditions, n);
  const auto mask = torch::full({n, 1}, conditions != nullptr && m.condition_dim > 0 ? 1.0f : 0.0f);
  auto x = torch::randn({n, m.dim}, m.generator);
  for (int64_t step = m.options.diffusion_steps - 1; step >= 0; --step) {
    const auto t = torch::full({n}, step, torch::kInt64);
    const double beta = m.betas[step].item<double>(), alpha = m.alphas[step].item<double>(),
                 ab = m.alpha_bars[step].item<double>();
    const auto eps = m.predict(x, c, mask, t);
    x = (x - (beta / std::sqrt(1 - ab)) * eps) / std::sqrt(alpha);
    if (step > 0) x = x + std::sqrt(beta) * torch::randn({n, m.dim}, m.generator);
  }
  const auto y = x.to(torch::kFloat64).contiguous();
  std::memcpy(out, y.data_ptr<double>(), sizeof(double) * static_cast<std::size_t>(y.numel()));
}

std::string Model::save() const {
  torch::serialize::OutputArchive archive;
  archive.write("format", torch::tensor({kFormat}, torch::kInt64));
  archive.write("shape", torch::tensor({impl_->dim, impl_->condition_dim, static_cast<int64_t>(impl_->options.hidden),
                                        static_cast<int64_t>(impl_->options.diffusion_steps)},
                                       torch::kInt64));
  impl_->net->save(archive);
  torch::serialize::OutputArchive optimizer;
  impl_->optimizer->save(optimizer);
  archive.write("optimizer", optimizer);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

void Model::load(const std::string& bytes) {
  torch::serialize::InputArchive archive;
  try {
    std::istringstream in(bytes);
    archive.load_from(in);
  } catch (const std::exception& e) {
    throw std::invalid_argument("not a diffusion state (unreadable: " + std::string(e.what()).substr(0, 200) + ")");
  }
  try {
    torch::Tensor format, shape;
    archive.read("format", format);
    if (format.numel() != 1 || format.item<int64_t>() != kFormat) throw std::invalid_argument("not a diffusion state");
    archive.read("shape", shape);
    if (shape.numel() != 4 || shape[0].item<int64_t>() != impl_->dim || shape[1].item<int64_t>() != impl_->condition_dim ||
        shape[2].item<int64_t>() != impl_->options.hidden || shape[3].item<int64_t>() != impl_->options.diffusion_steps)
      throw std::invalid_argument("the state is of another size (dim, condition_dim, hidden, diffusion_steps)");
    impl_->net->load(archive);
    torch::serialize::InputArchive optimizer;
    archive.read("optimizer", optimizer);
    impl_->optimizer->load(optimizer);
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    throw std::invalid_argument("incomplete diffusion state: " + std::string(e.what()).substr(0, 200));
  }
}

}  // namespace diffusion
