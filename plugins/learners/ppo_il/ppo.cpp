#include "ppo.hpp"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <cmath>
#include <condition_variable>
#include <functional>
#include <future>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace ppo {
namespace {

constexpr int64_t kFormat = 0x50504f494c31;  // "PPOIL1": first tensor of every checkpoint
constexpr double kObsClip = 5.0;             // normalised observations are clipped, as rl_games

double to_double(const std::string& key, const std::string& v) {
  try {
    std::size_t used = 0;
    const double d = std::stod(v, &used);
    if (used != v.size() || !std::isfinite(d)) throw std::invalid_argument(v);
    return d;
  } catch (const std::exception&) {
    throw std::invalid_argument("option '" + key + "': expected a number, got '" + v + "'");
  }
}

bool to_bool(const std::string& key, const std::string& v) {
  if (v == "true" || v == "1") return true;
  if (v == "false" || v == "0") return false;
  throw std::invalid_argument("option '" + key + "': expected true or false, got '" + v + "'");
}

// An integer of at least `lowest` (1: "a positive integer").
int to_int(const std::string& key, const std::string& v, int lowest = 1) {
  const double d = to_double(key, v);
  if (d < lowest || d != std::floor(d) || d > 1e9)
    throw std::invalid_argument("option '" + key + "': expected " +
                                (lowest == 1 ? std::string("a positive integer") : "an integer >= " + std::to_string(lowest)) +
                                ", got '" + v + "'");
  return static_cast<int>(d);
}

// The option table: key, documentation, and how it reads into / prints from Options.
struct OptionSpec {
  const char* key;
  const char* doc;
  void (*read)(Options&, const std::string& key, const std::string& value);
  std::string (*show)(const Options&);
};

std::string show_double(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

#define DOUBLE_OPTION(name, field, lo, hi, doc)                                                                  \
  OptionSpec {                                                                                                 \
    name, doc,                                                                                                 \
        [](Options& o, const std::string& k, const std::string& v) {                                           \
          const double d = to_double(k, v);                                                                    \
          if (!(d >= lo && d <= hi))                                                                           \
            throw std::invalid_argument("option '" + k + "': expected a value in [" #lo ", " #hi "], got " + v); \
          o.field = d;                                                                                         \
        },                                                                                                     \
        [](const Options& o) { return show_double(o.field); }                                                  \
  }
#define BOOL_OPTION(name, field, doc)                                                                              \
  OptionSpec {                                                                                                     \
    name, doc, [](Options& o, const std::string& k, const std::string& v) { o.field = to_bool(k, v); },            \
        [](const Options& o) { return std::string(o.field ? "true" : "false"); }                                   \
  }
#define INT_OPTION(name, field, lowest, doc)                                                                       \
  OptionSpec {                                                                                                     \
    name, doc, [](Options& o, const std::string& k, const std::string& v) { o.field = to_int(k, v, lowest); },    \
        [](const Options& o) { return std::to_string(o.field); }                                                   \
  }

const std::vector<OptionSpec>& option_specs() {
  static const std::vector<OptionSpec> specs = {
      {"hidden", "MLP widths of the actor and of the critic, comma-separated (ELU)",
       [](Options& o, const std::string& k, const std::string& v) {
         std::vector<int> widths;
         std::stringstream s(v);
         std::string part;
         while (std::getline(s, part, ',')) widths.push_back(to_int(k, part));
         if (widths.empty()) throw std::invalid_argument("option '" + k + "': expected widths like 256,128");
         o.hidden = widths;
       },
       [](const Options& o) {
         std::string out;
         for (int w : o.hidden) out += (out.empty() ? "" : ",") + std::to_string(w);
         return out;
       }},
      DOUBLE_OPTION("gamma", gamma, 0.0, 1.0, "discount"),
      DOUBLE_OPTION("lambda", lambda, 0.0, 1.0, "GAE lambda"),
      DOUBLE_OPTION("learning_rate", learning_rate, 1e-7, 1.0, "Adam step (initial, when adaptive)"),
      BOOL_OPTION("adaptive_lr", adaptive_lr, "adapt the step to keep the KL near kl_target"),
      DOUBLE_OPTION("kl_target", kl_target, 1e-6, 1.0, "target KL of the adaptive schedule"),
      INT_OPTION("critic_warmup", critic_warmup, 0,
                 "first updates in which the actor learns from the imitation term only (the critic learns)"),
      BOOL_OPTION("adapt_imitation_steps", adapt_imitation_steps,
                  "the adaptive step also follows the KL of updates that only imitate (warm-up, imitation_only)"),
      DOUBLE_OPTION("kl_stop", kl_stop, 0.0, 1e3,
                    "end an update early once its KL passes kl_stop * kl_target (0: run every mini-epoch)"),
      DOUBLE_OPTION("clip", clip, 0.0, 1.0, "PPO ratio clip"),
      DOUBLE_OPTION("entropy_coef", entropy_coef, 0.0, 1.0, "entropy bonus"),
      INT_OPTION("mini_epochs", mini_epochs, 1, "passes over each rollout"),
      INT_OPTION("minibatch", minibatch, 1, "rows per minibatch"),
      DOUBLE_OPTION("critic_coef", critic_coef, 0.0, 1e3, "value loss weight (times 0.5)"),
      DOUBLE_OPTION("grad_norm", grad_norm, 1e-6, 1e6, "gradient norm clip"),
      DOUBLE_OPTION("reward_scale", reward_scale, 1e-9, 1e9, "rewards are multiplied by this"),
      BOOL_OPTION("normalize_observations", normalize_observations, "running mean/std of the observations"),
      BOOL_OPTION("normalize_value", normalize_value, "running mean/std of the returns"),
      BOOL_OPTION("learned_sigma", learned_sigma, "learn the action std (else fixed)"),
      DOUBLE_OPTION("sigma", sigma, 1e-4, 10.0, "initial (or fixed) action std"),
      DOUBLE_OPTION("sigma_final", sigma_final, 0.0, 10.0, "the fixed std sigma anneals to (with sigma_anneal_updates)"),
      INT_OPTION("sigma_anneal_updates", sigma_anneal_updates, 0,
                 "updates over which a fixed sigma goes linearly to sigma_final (0: no annealing)"),
      DOUBLE_OPTION("c_sup", c_sup, 0.0, 1e6, "imitation weight (eq. 4), summed over a minibatch"),
      BOOL_OPTION("imitation_only", imitation_only, "the actor learns from the imitation term alone (needs c_sup > 0)"),
      INT_OPTION("threads", threads, 1, "torch intra-op threads"),
      BOOL_OPTION("critic_thread", critic_thread,
                  "the critic's forward-backward on a second thread beside the actor's (same results; "
                  "not with overlap or ranks)"),
      BOOL_OPTION("overlap", overlap,
                  "learn from a rollout while the next is collected (one update behind); false = strictly on-policy"),
      DOUBLE_OPTION("init_gain", init_gain, 0.0, 10.0, "gain of the actor's last layer at initialisation"),
  };
  return specs;
}

// values[0 .. count) summed over the group, in place.
void group_sum(const Group& group, double* values, std::size_t count) {
  if (group.ranks > 1) group.sum(values, count);
}

// Running mean and variance (Chan et al.'s parallel update), kept as double buffers of a module,
// of the group's rows: x (rows x d, float64) holds this rank's. The batch's mean and variance are
// summed over the group in two passes.
void rms_update(const Group& group, torch::Tensor& mean, torch::Tensor& var, torch::Tensor& count, const torch::Tensor& x) {
  const int64_t d = x.size(1);
  std::vector<double> sums(static_cast<std::size_t>(d) + 1);
  const auto column_sums = x.sum(0).contiguous();
  std::copy(column_sums.data_ptr<double>(), column_sums.data_ptr<double>() + d, sums.begin());
  sums[static_cast<std::size_t>(d)] = static_cast<double>(x.size(0));
  group_sum(group, sums.data(), sums.size());
  const double n = sums[static_cast<std::size_t>(d)];
  const auto batch_mean = torch::from_blob(sums.data(), {d}, torch::kFloat64).clone() / n;
  const auto squares = (x - batch_mean).pow(2).sum(0).contiguous();
  std::copy(squares.data_ptr<double>(), squares.data_ptr<double>() + d, sums.begin());
  group_sum(group, sums.data(), static_cast<std::size_t>(d));
  const auto batch_var = torch::from_blob(sums.data(), {d}, torch::kFloat64).clone() / n;
  const double c = count.item<double>();
  const auto delta = batch_mean - mean;
  const double total = c + n;
  const auto new_mean = mean + delta * (n / total);
  const auto m2 = var * c + batch_var * n + delta.pow(2) * (c * n / total);
  mean.copy_(new_mean);
  var.copy_(m2 / total);
  count.fill_(total);
}

torch::nn::Sequential mlp(int64_t in, const std::vector<int>& hidden, int64_t out, double last_gain) {
  torch::nn::Sequential net;
  int64_t width = in;
  for (int h : hidden) {
    net->push_back(torch::nn::Linear(width, h));
    net->push_back(torch::nn::ELU());
    width = h;
  }
  torch::nn::Linear last(width, out);
  {
    torch::NoGradGuard no_grad;
    last->weight.mul_(last_gain);
    last->bias.zero_();
  }
  net->push_back(last);
  return net;
}

struct Net : torch::nn::Module {
  torch::nn::Sequential actor{nullptr}, critic{nullptr};
  torch::Tensor log_std, obs_mean, obs_var, obs_count, ret_mean, ret_var, ret_count;

  Net(int64_t obs_dim, int64_t act_dim, const Options& o) {
    // A zero initial mean (init_gain 0): an untrained residual policy starts as replay.
    actor = register_module("actor", mlp(obs_dim, o.hidden, act_dim, o.init_gain));
    critic = register_module("critic", mlp(obs_dim, o.hidden, 1, 1.0));
    log_std = register_parameter("log_std", torch::full({act_dim}, std::log(o.sigma)), o.learned_sigma);
    const auto f64 = torch::TensorOptions().dtype(torch::kFloat64);
    obs_mean = register_buffer("obs_mean", torch::zeros({obs_dim}, f64));
    obs_var = register_buffer("obs_var", torch::ones({obs_dim}, f64));
    obs_count = register_buffer("obs_count", torch::full({1}, 1e-4, f64));
    ret_mean = register_buffer("ret_mean", torch::zeros({1}, f64));
    ret_var = register_buffer("ret_var", torch::ones({1}, f64));
    ret_count = register_buffer("ret_count", torch::full({1}, 1e-4, f64));
  }
};

torch::Tensor gaussian_log_prob(const torch::Tensor& a, const torch::Tensor& mu, const torch::Tensor& log_std) {
  const auto z = (a - mu) * torch::exp(-log_std);
  return (-0.5 * z.pow(2) - log_std - 0.5 * std::log(2.0 * M_PI)).sum(-1);
}

// KL(old || new) from log(new / old) at the old policy's samples: the k3 estimator, unbiased and
// >= 0, summed over the rows (the mean is the group's sum over its row count).
double kl_sum(const torch::Tensor& log_ratio) {
  return ((torch::exp(log_ratio) - 1) - log_ratio).to(torch::kFloat64).sum().item<double>();
}

torch::Tensor clipped_surrogate(const torch::Tensor& ratio, const torch::Tensor& advantage, double clip) {
  return -torch::min(ratio * advantage, torch::clamp(ratio, 1.0 - clip, 1.0 + clip) * advantage);
}

torch::Tensor from_doubles(const double* p, std::vector<int64_t> shape) {
  return torch::from_blob(const_cast<double*>(p), shape, torch::kFloat64).to(torch::kFloat32);
}

void to_doubles(const torch::Tensor& t, double* out) {
  const auto d = t.to(torch::kFloat64).contiguous();
  std::memcpy(out, d.data_ptr<double>(), sizeof(double) * static_cast<std::size_t>(d.numel()));
}

std::mutex& init_mutex() {  // torch's default generator seeds the initial weights
  static std::mutex m;
  return m;
}

}  // namespace

Options parse_options(const std::map<std::string, std::string>& text) {
  Options o;
  for (const auto& [key, value] : text) {
    const OptionSpec* spec = nullptr;
    for (const OptionSpec& s : option_specs())
      if (key == s.key) spec = &s;
    if (spec == nullptr) {
      std::string known;
      for (const OptionSpec& s : option_specs()) known += (known.empty() ? "" : ", ") + std::string(s.key);
      throw std::invalid_argument("unknown option '" + key + "' (known: " + known + ")");
    }
    spec->read(o, key, value);
  }
  if (o.imitation_only && o.c_sup <= 0)
    throw std::invalid_argument("option 'imitation_only': needs c_sup > 0 (the actor would learn nothing)");
  if (o.sigma_anneal_updates > 0 && o.learned_sigma)
    throw std::invalid_argument("option 'sigma_anneal_updates': anneals a fixed sigma; set learned_sigma=false");
  if (o.sigma_anneal_updates == 0 && o.sigma_final > 0)
    throw std::invalid_argument("option 'sigma_final': anneals over sigma_anneal_updates updates; set it (> 0)");
  if (o.sigma_anneal_updates > 0 && !(o.sigma_final >= 1e-4))
    throw std::invalid_argument("option 'sigma_final': expected a std >= 1e-4 to anneal to, got " +
                                std::to_string(o.sigma_final));
  return o;
}

std::string describe_options() {
  const Options defaults;
  std::string out;
  for (const OptionSpec& s : option_specs()) out += std::string(s.key) + " = " + s.show(defaults) + "  # " + s.doc + "\n";
  return out;
}

void gae(const double* rewards, const double* values, const uint8_t* dones, const double* last_values, std::size_t steps,
         std::size_t envs, double gamma, double lambda, double* advantages, double* returns) {
  for (std::size_t n = 0; n < envs; ++n) {
    double next_value = last_values[n], next_advantage = 0;
    for (std::size_t t = steps; t-- > 0;) {
      const std::size_t r = t * envs + n;
      const double live = dones[r] ? 0.0 : 1.0;
      const double delta = rewards[r] + gamma * next_value * live - values[r];
      next_advantage = delta + gamma * lambda * live * next_advantage;
      advantages[r] = next_advantage;
      returns[r] = next_advantage + values[r];
      next_value = values[r];
    }
  }
}

double surrogate_gradient(double ratio, double advantage, double clip) {
  auto r = torch::tensor({ratio}, torch::TensorOptions().dtype(torch::kFloat64).requires_grad(true));
  auto a = torch::tensor({advantage}, torch::kFloat64);
  clipped_surrogate(r, a, clip).sum().backward();
  return r.grad().item<double>();
}

double annealed_sigma(const Options& o, int64_t updates) {
  if (o.sigma_anneal_updates <= 0) return o.sigma;
  const double f = std::min(1.0, static_cast<double>(updates) / static_cast<double>(o.sigma_anneal_updates));
  return o.sigma + (o.sigma_final - o.sigma) * f;
}

double adapt_learning_rate(double lr, double kl, double kl_target) {
  if (kl > 2.0 * kl_target) return std::max(lr / 1.5, 1e-6);
  if (kl < 0.5 * kl_target) return std::min(lr * 1.5, 1e-2);
  return lr;
}

// A Net's parameters and buffers copied into another of the same shape.
void copy_net(Net& to, const Net& from) {
  torch::NoGradGuard no_grad;
  const auto tp = to.parameters(), fp = from.parameters();
  for (std::size_t i = 0; i < tp.size(); ++i) tp[i].copy_(fp[i]);
  const auto tb = to.buffers(), fb = from.buffers();
  for (std::size_t i = 0; i < tb.size(); ++i) tb[i].copy_(fb[i]);
}

// The rows of this rank's batch among the group's rows `idx` (world-major within a step: world n
// of rank r is the group's world r * envs + n), as indices into this rank's batch.
torch::Tensor local_rows(const torch::Tensor& idx, int64_t envs, const Group& group) {
  if (group.ranks == 1) return idx;
  const int64_t group_envs = envs * static_cast<int64_t>(group.ranks);
  const auto world = torch::remainder(idx, group_envs);
  const auto step = torch::div(idx, group_envs, "floor");
  const auto mine = torch::div(world, envs, "floor") == static_cast<int64_t>(group.rank);
  return (step * envs + torch::remainder(world, envs)).masked_select(mine);
}

// A rollout batch the learner owns, so that it can learn from it after update() has returned.
struct OwnedBatch {
  std::vector<double> observations, actions, log_probs, values, rewards, last_values, expert_actions, expert_mask;
  std::vector<uint8_t> dones;
  Batch view;

  explicit OwnedBatch(const Batch& b, std::size_t obs_dim, std::size_t act_dim) {
    const std::size_t rows = b.steps * b.envs;
    const auto copy = [](const double* p, std::size_t n, std::vector<double>& out) {
      if (p) out.assign(p, p + n);
      return p ? out.data() : nullptr;
    };
    view.steps = b.steps;
    view.envs = b.envs;
    view.observations = copy(b.observations, rows * obs_dim, observations);
    view.actions = copy(b.actions, rows * act_dim, actions);
    view.log_probs = copy(b.log_probs, rows, log_probs);
    view.values = copy(b.values, rows, values);
    view.rewards = copy(b.rewards, rows, rewards);
    view.last_values = copy(b.last_values, b.envs, last_values);
    view.expert_actions = copy(b.expert_actions, rows * act_dim, expert_actions);
    view.expert_mask = copy(b.expert_mask, rows, expert_mask);
    dones.assign(b.dones, b.dones + rows);
    view.dones = dones.data();
  }
};

// A thread that runs the jobs handed to it one at a time (the critic's half of each minibatch),
// its torch thread count set once (a new thread per job, each setting it, measured slower: the
// learner's share of bench_train 4.18 s against 3.89).
class Worker {
 public:
  explicit Worker(int threads) : thread_([this, threads] { run(threads); }) {}
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;
  ~Worker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  std::future<void> submit(std::function<void()> job) {
    std::packaged_task<void()> task(std::move(job));
    std::future<void> done = task.get_future();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      task_ = std::move(task);
      pending_ = true;
    }
    wake_.notify_all();
    return done;
  }

 private:
  void run(int threads) {
    torch::set_num_threads(threads);  // OpenMP's thread count is per thread
    for (;;) {
      std::packaged_task<void()> task;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return stop_ || pending_; });
        if (!pending_) return;
        task = std::move(task_);
        pending_ = false;
      }
      task();  // what it throws reaches the future
    }
  }
  std::mutex mutex_;
  std::condition_variable wake_;
  std::packaged_task<void()> task_;
  bool pending_ = false, stop_ = false;
  std::thread thread_;  // last: it starts once the rest exists
};

struct Learner::Impl {
  int64_t obs_dim, act_dim;
  Options o;
  Group group;
  std::vector<double> gradients;  // the flat gradient summed over the group
  std::shared_ptr<Net> net;     // what update() trains
  std::shared_ptr<Net> acting;  // what sampling act() uses: net, or with overlap its copy as of the last sync
  std::unique_ptr<torch::optim::Adam> optimizer;
  at::Generator generator;      // the update's minibatch order
  at::Generator act_generator;  // the exploration noise (apart, as the two may run at once)
  double lr;
  int64_t updates = 0;  // finished updates (the critic warm-up counts them)
  // With overlap: the update in flight, on its own copy of the batch, and the last finished one's stats.
  std::future<Stats> pending;
  std::unique_ptr<OwnedBatch> pending_batch;
  Stats last_stats;
  std::unique_ptr<Worker> critic_worker;  // with critic_thread, made at the first update

  Impl(std::size_t obs, std::size_t act, uint64_t seed, const Options& options, Group g)
      : obs_dim(static_cast<int64_t>(obs)),
        act_dim(static_cast<int64_t>(act)),
        o(options),
        group(std::move(g)),
        generator(at::make_generator<at::CPUGeneratorImpl>(seed)),
        act_generator(at::make_generator<at::CPUGeneratorImpl>(seed ^ 0x9e3779b97f4a7c15ull)),
        lr(options.learning_rate) {
    if (group.ranks > 1 && !group.sum) throw std::invalid_argument("a group of ranks without a sum");
    if (group.ranks > 1 && o.overlap)
      throw std::invalid_argument("option 'overlap': not across ranks (an update in flight would call the collective "
                                  "from a second thread); set overlap=false");
    torch::set_num_threads(o.threads);
    {
      std::lock_guard<std::mutex> lock(init_mutex());
      torch::manual_seed(seed);
      net = std::make_shared<Net>(obs_dim, act_dim, o);
    }
    acting = net;
    if (o.overlap) {
      acting = std::make_shared<Net>(obs_dim, act_dim, o);
      copy_net(*acting, *net);
    }
    optimizer = std::make_unique<torch::optim::Adam>(net->parameters(), torch::optim::AdamOptions(lr).eps(1e-8));
  }
  ~Impl() {
    if (pending.valid()) pending.wait();
  }

  // Waits for the update in flight (rethrowing what it threw); acting becomes the latest net.
  void sync() {
    if (pending.valid()) {
      last_stats = pending.get();
      pending_batch.reset();
    }
    if (acting != net) copy_net(*acting, *net);
  }

  torch::Tensor normalise(const Net& with, const torch::Tensor& x) const {
    if (!o.normalize_observations) return x;
    const auto mean = with.obs_mean.to(torch::kFloat32), scale = torch::rsqrt(with.obs_var + 1e-8).to(torch::kFloat32);
    return torch::clamp((x - mean) * scale, -kObsClip, kObsClip);
  }
  torch::Tensor value_out(const Net& with, const torch::Tensor& normalised_value) const {
    if (!o.normalize_value) return normalised_value;
    return normalised_value * torch::sqrt(with.ret_var + 1e-8).to(torch::kFloat32) + with.ret_mean.to(torch::kFloat32);
  }
  void set_lr(double value) {
    lr = value;
    for (auto& param_group : optimizer->param_groups())
      static_cast<torch::optim::AdamOptions&>(param_group.options()).lr(lr);
  }
  Stats learn(const Batch& batch);
  // The batch's advantages (normalised over the group) and value targets (normalised with the
  // running return statistics when normalize_value), float32, in the learner's reward units.
  std::pair<torch::Tensor, torch::Tensor> advantages_and_returns(const Batch& batch);

  // Every rank's minibatch gradient summed: each rank's loss is its rows' share of the group's.
  void sum_gradients() {
    if (group.ranks == 1) return;
    const auto params = net->parameters();
    std::size_t at = 0;
    for (const auto& p : params) at += p.requires_grad() ? static_cast<std::size_t>(p.numel()) : 0;
    gradients.assign(at, 0.0);
    at = 0;
    for (const auto& p : params) {
      if (!p.requires_grad()) continue;
      if (p.grad().defined()) {
        const auto g = p.grad().contiguous();
        std::copy(g.data_ptr<float>(), g.data_ptr<float>() + g.numel(), gradients.begin() + static_cast<long>(at));
      }
      at += static_cast<std::size_t>(p.numel());
    }
    group.sum(gradients.data(), gradients.size());
    at = 0;
    for (auto p : params) {
      if (!p.requires_grad()) continue;
      if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
      auto g = p.mutable_grad();
      const auto summed = torch::from_blob(gradients.data() + at, p.sizes(), torch::kFloat64);
      g.copy_(summed);
      at += static_cast<std::size_t>(p.numel());
    }
  }
  // The mean of a quantity summed over this rank's rows: (sum, count) summed over the group.
  double group_mean(double local_sum, double local_count) const {
    double v[2] = {local_sum, local_count};
    group_sum(group, v, 2);
    return v[1] > 0 ? v[0] / v[1] : 0.0;
  }
};

Learner::Learner(std::size_t observation_dim, std::size_t action_dim, uint64_t seed, const Options& options, Group group)
    : impl_(std::make_unique<Impl>(observation_dim, action_dim, seed, options, std::move(group))) {}
Learner::~Learner() = default;

void Learner::act(const double* observations, std::size_t count, bool deterministic, double* actions, double* means,
                  double* log_probs, double* values) {
  Impl& m = *impl_;
  // Sampling acts on the collecting copy; a deterministic act (validation, evaluation) sees the
  // latest parameters, the ones save() writes.
  if (deterministic) m.sync();
  Net& net = *m.acting;
  torch::NoGradGuard no_grad;
  const auto x = m.normalise(net, from_doubles(observations, {static_cast<int64_t>(count), m.obs_dim}));
  const auto mu = net.actor->forward(x);
  auto a = mu;
  if (!deterministic) {
    // The group's noise, all ranks' rows drawn in rank order, and this rank's used: the group acts
    // as one learner over the worlds of all ranks.
    const auto n = static_cast<int64_t>(count), ranks = static_cast<int64_t>(m.group.ranks);
    const auto noise = torch::randn({ranks * n, m.act_dim}, m.act_generator, torch::kFloat32)
                           .narrow(0, static_cast<int64_t>(m.group.rank) * n, n);
    a = mu + torch::exp(net.log_std) * noise;
  }
  to_doubles(a, actions);
  if (means) to_doubles(mu, means);
  if (log_probs) to_doubles(gaussian_log_prob(a, mu, net.log_std), log_probs);
  if (values) to_doubles(m.value_out(net, net.critic->forward(x).squeeze(-1)), values);
}

Stats Learner::update(const Batch& b) {
  Impl& m = *impl_;
  if (b.steps * b.envs == 0) throw std::invalid_argument("empty rollout batch");
  m.sync();
  if (!m.o.overlap) return m.learn(b);
  // The next rollout is collected by the parameters as they are now while this one is learned
  // from: PPO's ratio is against the behaviour policy's log-probabilities, which the batch carries.
  m.pending_batch = std::make_unique<OwnedBatch>(b, static_cast<std::size_t>(m.obs_dim), static_cast<std::size_t>(m.act_dim));
  const Batch* view = &m.pending_batch->view;
  m.pending = std::async(std::launch::async, [&m, view] {
    torch::set_num_threads(m.o.threads);  // OpenMP's thread count is per thread
    return m.learn(*view);
  });
  return m.last_stats;
}

std::pair<torch::Tensor, torch::Tensor> Learner::Impl::advantages_and_returns(const Batch& b) {
  Impl& m = *this;
  const std::size_t rows = b.steps * b.envs;
  // Advantages and returns in the learner's units (scaled rewards; values as act() gave them).
  std::vector<double> rewards(rows), advantages(rows), returns(rows);
  for (std::size_t r = 0; r < rows; ++r) rewards[r] = b.rewards[r] * m.o.reward_scale;
  gae(rewards.data(), b.values, b.dones, b.last_values, b.steps, b.envs, m.o.gamma, m.o.lambda, advantages.data(),
      returns.data());
  const auto n = static_cast<int64_t>(rows);
  // The group's rows: this rank's are rows of its worlds among the group's (local_rows).
  const auto group_rows = static_cast<int64_t>(rows * m.group.ranks);
  // Advantages normalised by the group's mean and (unbiased) standard deviation.
  double adv_mean = 0, adv_var = 0;
  for (double a : advantages) adv_mean += a;
  adv_mean = m.group_mean(adv_mean, static_cast<double>(rows));
  for (double a : advantages) adv_var += (a - adv_mean) * (a - adv_mean);
  group_sum(m.group, &adv_var, 1);
  const double adv_std = std::sqrt(adv_var / static_cast<double>(std::max<int64_t>(group_rows - 1, 1)));
  auto adv = torch::from_blob(advantages.data(), {n}, torch::kFloat64).clone();
  adv = ((adv - adv_mean) / (adv_std + 1e-8)).to(torch::kFloat32);
  auto ret = torch::from_blob(returns.data(), {n}, torch::kFloat64).clone();
  if (m.o.normalize_value) {
    torch::NoGradGuard no_grad;
    rms_update(m.group, m.net->ret_mean, m.net->ret_var, m.net->ret_count, ret.unsqueeze(1));
    ret = (ret - m.net->ret_mean) * torch::rsqrt(m.net->ret_var + 1e-8);
  }
  return {adv, ret.to(torch::kFloat32)};
}

Stats Learner::Impl::learn(const Batch& b) {
  Impl& m = *this;
  const std::size_t rows = b.steps * b.envs;
  const auto n = static_cast<int64_t>(rows);
  const auto group_rows = static_cast<int64_t>(rows * m.group.ranks);  // this rank's rows: local_rows
  const auto [adv, ret] = advantages_and_returns(b);
  const auto raw_obs = torch::from_blob(const_cast<double*>(b.observations), {n, m.obs_dim}, torch::kFloat64);
  const auto obs = m.normalise(*m.net, raw_obs.to(torch::kFloat32));
  const auto act = from_doubles(b.actions, {n, m.act_dim});
  const auto old_logp = from_doubles(b.log_probs, {n});
  const bool supervised = b.expert_actions != nullptr && m.o.c_sup > 0;
  torch::Tensor expert, mask;
  if (supervised) {
    expert = from_doubles(b.expert_actions, {n, m.act_dim});
    mask = b.expert_mask ? from_doubles(b.expert_mask, {n}) : torch::ones({n});
  }

  Stats s;
  double labelled = 0;
  int minibatches = 0;
  // Minibatches of the group's rows (every rank draws the same order); each rank's loss is its
  // rows' share (sums over its rows divided by the minibatch size), so the gradients summed over
  // the group are the minibatch's.
  const int64_t size = std::min<int64_t>(m.o.minibatch, group_rows);
  const double share = 1.0 / static_cast<double>(size);
  bool stopped = false;
  const bool actor_learns = !m.o.imitation_only && m.updates >= m.o.critic_warmup;
  // The critic on its own thread only where a core would idle: not beside an overlapped update's
  // collection, nor beside other ranks' processes.
  const bool critic_thread = m.o.critic_thread && !m.o.overlap && m.group.ranks == 1;
  for (int epoch = 0; epoch < m.o.mini_epochs && !stopped; ++epoch) {
    const auto perm = torch::randperm(group_rows, m.generator, torch::kInt64);
    for (int64_t start = 0; start + size <= group_rows; start += size) {
      const auto idx = local_rows(perm.slice(0, start, start + size), static_cast<int64_t>(b.envs), m.group);
      const auto rows_obs = obs.index_select(0, idx);
      const auto mu = m.net->actor->forward(rows_obs);
      const auto logp = gaussian_log_prob(act.index_select(0, idx), mu, m.net->log_std);
      const auto ratio = torch::exp(logp - old_logp.index_select(0, idx));
      if (m.o.kl_stop > 0 && minibatches > 0) {  // how far the steps so far have moved the policy
        torch::NoGradGuard no_grad;
        const double kl = m.group_mean(kl_sum(logp.detach() - old_logp.index_select(0, idx)),
                                       static_cast<double>(idx.size(0)));
        if (kl > m.o.kl_stop * m.o.kl_target) {
          stopped = true;
          break;
        }
      }
      m.optimizer->zero_grad();
      // The critic's loss and gradient. The two networks share no parameter, so this may run on a
      // second thread beside the actor's: each parameter's gradient is the one the summed loss gives.
      torch::Tensor value_loss;
      const auto critic_part = [&] {
        const auto value = m.net->critic->forward(rows_obs).squeeze(-1);
        value_loss = (value - ret.index_select(0, idx)).pow(2).sum() * share;
        (0.5 * m.o.critic_coef * value_loss).backward();
      };
      std::future<void> critic_job;
      struct WaitAtExit {  // the job uses this scope's tensors: never leave it while the job runs
        std::future<void>& job;
        ~WaitAtExit() {
          if (job.valid()) job.wait();
        }
      } wait_at_exit{critic_job};
      if (critic_thread) {
        if (!m.critic_worker) m.critic_worker = std::make_unique<Worker>(m.o.threads);
        critic_job = m.critic_worker->submit(critic_part);
      } else {
        critic_part();
      }
      const auto policy_loss = clipped_surrogate(ratio, adv.index_select(0, idx), m.o.clip).sum() * share;
      const auto entropy = (0.5 + 0.5 * std::log(2.0 * M_PI) + m.net->log_std).sum();
      torch::Tensor actor_loss;  // undefined while nothing trains the actor
      const auto add = [&actor_loss](const torch::Tensor& term) { actor_loss = actor_loss.defined() ? actor_loss + term : term; };
      if (actor_learns) add(policy_loss);
      if (actor_learns && m.group.rank == 0) add(-m.o.entropy_coef * entropy);  // once in the group's sum
      if (supervised) {
        const auto w = mask.index_select(0, idx);
        const auto error = (mu - expert.index_select(0, idx)).pow(2).sum(-1);
        add(m.o.c_sup * (w * error).sum());
        s.imitation_loss += (w * error).sum().item<double>();
        labelled += w.sum().item<double>();
      }
      if (actor_loss.defined()) actor_loss.backward();
      if (critic_job.valid()) critic_job.get();  // rethrows what the critic's thread threw
      m.sum_gradients();
      torch::nn::utils::clip_grad_norm_(m.net->parameters(), m.o.grad_norm);
      m.optimizer->step();
      {
        torch::NoGradGuard no_grad;
        s.clip_fraction += ((ratio.detach() - 1).abs() > m.o.clip).to(torch::kFloat64).sum().item<double>() * share;
      }
      s.policy_loss += policy_loss.item<double>();
      s.value_loss += value_loss.item<double>();
      s.entropy += entropy.item<double>();
      ++minibatches;
    }
  }
  // The update's KL from the behaviour policy over the whole batch, after its last step: what the
  // adaptive schedule holds near kl_target. Adapting on each minibatch's KL before its step reads
  // ~0 on every update's first minibatch and raises the step there (measured: 5-12x the target).
  {
    torch::NoGradGuard no_grad;
    s.kl = m.group_mean(kl_sum(gaussian_log_prob(act, m.net->actor->forward(obs), m.net->log_std) - old_logp),
                        static_cast<double>(rows));
  }
  const bool actor_moved = actor_learns || (m.o.adapt_imitation_steps && supervised);
  if (m.o.adaptive_lr && actor_moved) m.set_lr(adapt_learning_rate(m.lr, s.kl, m.o.kl_target));
  ++m.updates;
  if (m.o.sigma_anneal_updates > 0) {  // the std the next rollout samples with
    torch::NoGradGuard no_grad;
    m.net->log_std.fill_(std::log(annealed_sigma(m.o, m.updates)));
  }
  if (m.o.normalize_observations) {
    torch::NoGradGuard no_grad;
    rms_update(m.group, m.net->obs_mean, m.net->obs_var, m.net->obs_count, raw_obs);
  }
  double sums[5] = {s.policy_loss, s.value_loss, s.clip_fraction, s.imitation_loss, labelled};  // this rank's shares
  group_sum(m.group, sums, 5);
  s.policy_loss = sums[0];
  s.value_loss = sums[1];
  s.clip_fraction = sums[2];
  s.imitation_loss = sums[3];
  labelled = sums[4];
  s.policy_loss /= minibatches;
  s.value_loss /= minibatches;
  s.entropy /= minibatches;
  s.clip_fraction /= minibatches;
  s.imitation_loss = labelled > 0 ? s.imitation_loss / labelled : 0.0;
  s.learning_rate = m.lr;
  s.sigma = torch::exp(m.net->log_std).mean().item<double>();
  return s;
}

std::string Learner::save() const {
  Impl& m = *impl_;
  m.sync();
  torch::serialize::OutputArchive archive;
  archive.write("format", torch::tensor({kFormat}, torch::kInt64));
  std::vector<int64_t> shape{m.obs_dim, m.act_dim, m.o.learned_sigma ? 1 : 0};
  shape.insert(shape.end(), m.o.hidden.begin(), m.o.hidden.end());
  archive.write("shape", torch::tensor(shape, torch::kInt64));
  archive.write("learning_rate", torch::tensor({m.lr}, torch::kFloat64));
  archive.write("generator", m.generator.get_state());
  archive.write("act_generator", m.act_generator.get_state());
  archive.write("updates", torch::tensor({m.updates}, torch::kInt64));
  m.net->save(archive);
  torch::serialize::OutputArchive optimizer;
  m.optimizer->save(optimizer);
  archive.write("optimizer", optimizer);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

std::string Learner::export_torchscript() const {
  Impl& m = *impl_;
  m.sync();
  const Net& net = *m.net;
  torch::NoGradGuard no_grad;
  torch::jit::Module module("__torch__.dextrack.Policy");
  module.register_attribute("observation_dim", c10::IntType::get(), m.obs_dim);
  module.register_attribute("action_dim", c10::IntType::get(), m.act_dim);
  std::ostringstream source;
  source << "def forward(self, observation: Tensor) -> Tensor:\n"
         << "    x = observation.float()\n";
  if (m.o.normalize_observations) {
    module.register_buffer("observation_mean", net.obs_mean.to(torch::kFloat32).clone());
    module.register_buffer("observation_scale", torch::rsqrt(net.obs_var + 1e-8).to(torch::kFloat32).clone());
    source << "    x = torch.clamp((x - self.observation_mean) * self.observation_scale, " << -kObsClip << ", " << kObsClip
           << ")\n";
  }
  int layer = 0;
  for (const auto& child : net.actor->children()) {
    if (const auto* linear = child->as<torch::nn::Linear>()) {
      module.register_buffer("weight_" + std::to_string(layer), linear->weight.detach().clone());
      module.register_buffer("bias_" + std::to_string(layer), linear->bias.detach().clone());
      source << "    x = torch.linear(x, self.weight_" << layer << ", self.bias_" << layer << ")\n";
      ++layer;
    } else {
      source << "    x = torch.elu(x)\n";  // torch::nn::ELU, alpha 1
    }
  }
  source << "    return torch.clamp(x, -1.0, 1.0)\n";
  module.define(source.str());
  std::ostringstream out;
  module.save(out);
  return out.str();
}

void Learner::load(const std::string& bytes) {
  Impl& m = *impl_;
  m.sync();
  torch::serialize::InputArchive archive;
  try {
    std::istringstream in(bytes);
    archive.load_from(in);
  } catch (const std::exception& e) {
    throw std::invalid_argument("not a ppo_il checkpoint (unreadable: " + std::string(e.what()).substr(0, 200) + ")");
  }
  try {
    torch::Tensor format, shape, lr, generator, act_generator;
    archive.read("format", format);
    if (format.numel() != 1 || format.item<int64_t>() != kFormat) throw std::invalid_argument("not a ppo_il checkpoint");
    archive.read("shape", shape);
    std::vector<int64_t> expected{m.obs_dim, m.act_dim, m.o.learned_sigma ? 1 : 0};
    expected.insert(expected.end(), m.o.hidden.begin(), m.o.hidden.end());
    const std::vector<int64_t> found(shape.data_ptr<int64_t>(), shape.data_ptr<int64_t>() + shape.numel());
    if (found != expected) {
      auto text = [](const std::vector<int64_t>& v) {
        std::string s;
        for (int64_t x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
        return s;
      };
      throw std::invalid_argument("checkpoint shape (observations, actions, learned sigma, hidden) " + text(found) +
                                  " does not match this learner's " + text(expected));
    }
    archive.read("learning_rate", lr);
    archive.read("generator", generator);
    const bool has_act_generator = archive.try_read("act_generator", act_generator);  // absent before overlap
    torch::Tensor updates;
    m.updates = archive.try_read("updates", updates) ? updates.item<int64_t>() : 0;  // absent before the warm-up
    m.net->load(archive);
    torch::serialize::InputArchive optimizer;
    archive.read("optimizer", optimizer);
    m.optimizer->load(optimizer);
    m.generator.set_state(generator);
    if (has_act_generator) m.act_generator.set_state(act_generator);
    m.set_lr(lr.item<double>());
    m.sync();
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    throw std::invalid_argument("incomplete ppo_il checkpoint: " + std::string(e.what()).substr(0, 200));
  }
}

}  // namespace ppo
