// PPO with action supervision (DexTrack's eq. 4) on libtorch. This header hides torch so that
// only ppo.cpp pays its compile time; the plugin entry points and the tests include this alone.
//
// Loss per minibatch:  policy (clipped surrogate) + 0.5 * critic_coef * value loss
//                      - entropy_coef * entropy + c_sup * sum_i mask_i * |mu(o_i) - a_expert_i|^2
// The imitation term is a sum over the minibatch's rows, as the paper writes it (so its weight
// relative to the mean PPO terms grows with the minibatch size); the others are means.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace ppo {

struct Options {
  std::vector<int> hidden{256, 128, 64};  // actor and critic MLP widths (ELU)
  double gamma = 0.99;
  double lambda = 0.95;        // GAE
  double learning_rate = 5e-4;
  bool adaptive_lr = true;     // rl_games' KL-adaptive schedule
  double kl_target = 0.008;
  // Stop an update's remaining minibatches once the KL from the rollout's policy passes
  // kl_stop * kl_target (0: never). The adaptive step reacts only after a step has been taken.
  double kl_stop = 0.0;
  // Updates at the start during which only the critic (and the imitation term) learns: the
  // advantages of an untrained critic point the actor in its errors' directions.
  int critic_warmup = 0;
  // The KL-adaptive step also after updates in which the actor learns from the imitation term
  // alone (the critic warm-up; imitation_only). Off: those keep learning_rate, and on LEAP's
  // flywheel the warm-up's imitation alone moved the policy by a KL of 1.8 an update (README).
  bool adapt_imitation_steps = false;
  double clip = 0.2;
  double entropy_coef = 0.0;
  int mini_epochs = 5;
  int minibatch = 1024;        // rows per minibatch
  double critic_coef = 4.0;
  double grad_norm = 1.0;
  double reward_scale = 0.01;
  bool normalize_observations = true;
  bool normalize_value = true;
  bool learned_sigma = false;  // fixed sigma by default, as DexTrack
  double sigma = 0.3;          // initial (or fixed) action standard deviation
  // A fixed sigma annealed linearly from `sigma` to `sigma_final` over the first
  // `sigma_anneal_updates` updates, then held (0: no annealing). Exploration wide early, narrow
  // once the policy tracks: the cumulative residual integrates the noise of every step.
  double sigma_final = 0.0;
  int sigma_anneal_updates = 0;
  double c_sup = 5e-4;         // imitation weight
  // The actor learns from the imitation term alone (no policy gradient; the critic still learns):
  // the check that demonstrations can be learned from the observation at all.
  bool imitation_only = false;
  // Learn from a rollout while the next one is collected, by the parameters as they were before
  // (one update behind; update() returns the previous update's stats). Off by default: the lag
  // measured worse learning (README, issue 15); on, training runs ~1.3x faster.
  bool overlap = false;
  // The critic's forward-backward on a second thread beside the actor's, in an on-policy update
  // of one process (the networks share no parameter: the same gradients, bit for bit). The
  // update's BLAS work is too small for torch's own threads (measured slower), not for two.
  bool critic_thread = true;
  int threads = 1;             // torch intra-op threads (more spin-wait against the physics threads: measured no faster)
  // The actor's last layer is scaled by this at initialisation. 0: the mean residual starts at
  // exactly 0 (replay), so no bias is integrated by the cumulative residual before learning sets one.
  double init_gain = 0.0;
};

// Parses key/value text options; throws std::invalid_argument naming an unknown key or a bad value.
Options parse_options(const std::map<std::string, std::string>& text);
// Every option with its default, one "key = value  # doc" line each.
std::string describe_options();

// Generalised advantage estimation over `steps` x `envs` rows (row = t * envs + n): advantages
// and returns (= advantages + values). dones[r] = 1 ends the episode after row r (no bootstrap).
void gae(const double* rewards, const double* values, const uint8_t* dones, const double* last_values, std::size_t steps,
         std::size_t envs, double gamma, double lambda, double* advantages, double* returns);

// d(clipped surrogate loss)/d(ratio) for one sample, computed by autograd: negative when raising
// the ratio lowers the loss (positive advantage inside the clip range), zero where clipped.
double surrogate_gradient(double ratio, double advantage, double clip);

// The KL-adaptive step (rl_games): lr / 1.5 when kl > 2 target, lr * 1.5 when kl < target / 2,
// within [1e-6, 1e-2].
double adapt_learning_rate(double lr, double kl, double kl_target);

// The fixed std after `updates` updates: sigma, or with sigma_anneal_updates the linear anneal.
double annealed_sigma(const Options& o, int64_t updates);

struct Batch {
  std::size_t steps = 0, envs = 0;
  const double *observations = nullptr, *actions = nullptr, *log_probs = nullptr, *values = nullptr,
               *rewards = nullptr, *last_values = nullptr, *expert_actions = nullptr, *expert_mask = nullptr;
  const uint8_t* dones = nullptr;
};

struct Stats {
  double policy_loss = 0, value_loss = 0, imitation_loss = 0, entropy = 0, kl = 0, learning_rate = 0,
         clip_fraction = 0, sigma = 0;
};

// The processes that learn as one (data-parallel training): this one's rank, and the in-place
// element-wise sum over all of them. Every rank holds `envs` worlds of each batch; world n of rank
// r is world r * envs + n of the group's batch, and the group's update is the one a lone learner
// would make from that whole batch (the minibatch gradients, advantage statistics, normalisers and
// KL are sums over the ranks). Sampling act() draws the group's noise and uses this rank's rows.
struct Group {
  std::size_t rank = 0, ranks = 1;
  std::function<void(double* values, std::size_t count)> sum;  // needed when ranks > 1
};

class Learner {
 public:
  // Throws std::invalid_argument for options the group cannot have (overlap across ranks).
  Learner(std::size_t observation_dim, std::size_t action_dim, uint64_t seed, const Options& options,
          Group group = {});
  ~Learner();
  Learner(const Learner&) = delete;
  Learner& operator=(const Learner&) = delete;

  // Any of means, log_probs, values may be null.
  void act(const double* observations, std::size_t count, bool deterministic, double* actions, double* means,
           double* log_probs, double* values);
  // With overlap, returns at once (the stats are the previous update's); act(deterministic),
  // save and load wait for it.
  Stats update(const Batch& batch);
  std::string save() const;
  void load(const std::string& bytes);  // throws std::invalid_argument saying why
  // The deterministic policy as a TorchScript module (torch.jit.load opens it): forward(raw
  // observations, float64 or float32) = clamp(actor(normalised observations), -1, 1) in float32,
  // the same operations as act(deterministic) and the host's clamp.
  std::string export_torchscript() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ppo
