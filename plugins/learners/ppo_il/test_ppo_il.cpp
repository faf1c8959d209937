// PPO's pieces on hand-computed cases, and the imitation term on a fixed batch.
#include <catch2/catch.hpp>

#include <dextrack/testing/thread_ranks.hpp>
#include <cmath>
#include <algorithm>
#include <memory>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "ppo.hpp"

TEST_CASE("GAE matches a hand computation, with and without episode ends") {
  const double rewards[] = {1, 2, 3}, values[] = {0.5, 1.0, 1.5}, last[] = {2.0};
  double adv[3], ret[3];
  const uint8_t end_at_last[] = {0, 0, 1};
  ppo::gae(rewards, values, end_at_last, last, 3, 1, 0.9, 0.8, adv, ret);
  // t=2: 3 - 1.5; t=1: (2 + 0.9*1.5 - 1) + 0.72*1.5; t=0: (1 + 0.9 - 0.5) + 0.72*A1
  CHECK(adv[2] == Approx(1.5));
  CHECK(adv[1] == Approx(3.43));
  CHECK(adv[0] == Approx(3.8696));
  CHECK(ret[0] == Approx(3.8696 + 0.5));
  const uint8_t open_ended[] = {0, 0, 0};  // bootstraps from the last value
  ppo::gae(rewards, values, open_ended, last, 3, 1, 0.9, 0.8, adv, ret);
  CHECK(adv[2] == Approx(3.3));
  CHECK(adv[1] == Approx(4.726));
  CHECK(adv[0] == Approx(4.80272));
  const uint8_t end_first[] = {1, 0, 0};  // nothing flows back across an episode end
  ppo::gae(rewards, values, end_first, last, 3, 1, 0.9, 0.8, adv, ret);
  CHECK(adv[0] == Approx(0.5));
}

TEST_CASE("GAE keeps environments apart (row = t * envs + n)") {
  const double rewards[] = {1, 10, 1, 10}, values[] = {0, 0, 0, 0}, last[] = {0, 0};
  const uint8_t dones[] = {0, 0, 1, 1};
  double adv[4], ret[4];
  ppo::gae(rewards, values, dones, last, 2, 2, 1.0, 1.0, adv, ret);
  CHECK(adv[0] == Approx(2.0));
  CHECK(adv[1] == Approx(20.0));
}

TEST_CASE("the clipped objective's gradient has the right sign and vanishes where clipped") {
  CHECK(ppo::surrogate_gradient(1.0, 1.0, 0.2) == Approx(-1.0));   // good action: raise its probability
  CHECK(ppo::surrogate_gradient(1.0, -1.0, 0.2) == Approx(1.0));   // bad action: lower it
  CHECK(ppo::surrogate_gradient(1.5, 1.0, 0.2) == Approx(0.0));    // already raised past 1 + clip
  CHECK(ppo::surrogate_gradient(0.5, -1.0, 0.2) == Approx(0.0));   // already lowered past 1 - clip
  CHECK(ppo::surrogate_gradient(0.5, 1.0, 0.2) == Approx(-1.0));   // lowered a good action: undo
}

TEST_CASE("the KL-adaptive step shrinks on large KL, grows on small, within bounds") {
  CHECK(ppo::adapt_learning_rate(1e-3, 0.02, 0.008) == Approx(1e-3 / 1.5));
  CHECK(ppo::adapt_learning_rate(1e-3, 0.001, 0.008) == Approx(1.5e-3));
  CHECK(ppo::adapt_learning_rate(1e-3, 0.008, 0.008) == Approx(1e-3));
  CHECK(ppo::adapt_learning_rate(1e-6, 1.0, 0.008) == Approx(1e-6));
  CHECK(ppo::adapt_learning_rate(1e-2, 0.0, 0.008) == Approx(1e-2));
}

TEST_CASE("options: defaults as DexTrack's, unknown keys and bad values refused by name") {
  const ppo::Options o = ppo::parse_options({});
  CHECK(o.gamma == 0.99);
  CHECK(o.lambda == 0.95);
  CHECK(o.learning_rate == 5e-4);
  CHECK(o.kl_target == 0.008);
  CHECK(o.clip == 0.2);
  CHECK(o.mini_epochs == 5);
  CHECK(o.critic_coef == 4.0);
  CHECK(o.grad_norm == 1.0);
  CHECK(o.reward_scale == 0.01);
  CHECK(o.c_sup == 5e-4);
  CHECK_FALSE(o.learned_sigma);
  CHECK(o.init_gain == 0.0);
  CHECK(o.threads == 1);
  CHECK_FALSE(o.overlap);
  CHECK(o.critic_warmup == 0);
  CHECK_FALSE(o.adapt_imitation_steps);
  CHECK(o.kl_stop == 0.0);
  CHECK(ppo::parse_options({{"critic_warmup", "0"}}).critic_warmup == 0);
  CHECK_THROWS_WITH(ppo::parse_options({{"critic_warmup", "-1"}}), Catch::Contains("critic_warmup"));
  CHECK_THROWS_WITH(ppo::parse_options({{"imitation_only", "true"}, {"c_sup", "0"}}), Catch::Contains("imitation_only"));
  CHECK(ppo::parse_options({{"hidden", "32,16"}}).hidden == std::vector<int>{32, 16});
  CHECK_THROWS_WITH(ppo::parse_options({{"gama", "0.9"}}), Catch::Contains("unknown option 'gama'"));
  CHECK_THROWS_WITH(ppo::parse_options({{"gamma", "high"}}), Catch::Contains("expected a number"));
  CHECK_THROWS_WITH(ppo::parse_options({{"clip", "3"}}), Catch::Contains("clip"));
  CHECK_THROWS_WITH(ppo::parse_options({{"hidden", "32,-1"}}), Catch::Contains("positive integer"));
}

namespace {

struct Fixed {
  static constexpr std::size_t obs = 3, act = 2, rows = 128;
  std::vector<double> o = std::vector<double>(rows * obs), a = std::vector<double>(rows * act),
                      logp = std::vector<double>(rows), v = std::vector<double>(rows),
                      r = std::vector<double>(rows, 0.0), last = std::vector<double>(rows, 0.0),
                      expert = std::vector<double>(rows * act, 0.7), mask = std::vector<double>(rows, 1.0);
  std::vector<uint8_t> done = std::vector<uint8_t>(rows, 1);
  Fixed() {
    std::mt19937 rng(4);
    std::normal_distribution<double> g;
    for (double& x : o) x = g(rng);
  }
  ppo::Batch batch(ppo::Learner& l) {
    l.act(o.data(), rows, false, a.data(), nullptr, logp.data(), v.data());
    ppo::Batch b;
    b.steps = 1;
    b.envs = rows;
    b.observations = o.data();
    b.actions = a.data();
    b.log_probs = logp.data();
    b.values = v.data();
    b.rewards = r.data();
    b.dones = done.data();
    b.last_values = last.data();
    b.expert_actions = expert.data();
    b.expert_mask = mask.data();
    return b;
  }
  // Mean |mu - 0.7| over the labelled (mask 1) and the unlabelled rows.
  std::pair<double, double> errors(ppo::Learner& l) {
    std::vector<double> mu(rows * act);
    l.act(o.data(), rows, true, mu.data(), nullptr, nullptr, nullptr);
    double e[2] = {0, 0}, n[2] = {0, 0};
    for (std::size_t i = 0; i < rows; ++i)
      for (std::size_t d = 0; d < act; ++d) {
        const int k = mask[i] > 0 ? 0 : 1;
        e[k] += std::abs(mu[i * act + d] - 0.7);
        n[k] += 1;
      }
    return {e[0] / std::max(1.0, n[0]), e[1] / std::max(1.0, n[1])};
  }
};

}  // namespace

TEST_CASE("the imitation term pulls the mean toward the expert actions on a fixed batch") {
  Fixed f;
  ppo::Options o;
  o.hidden = {32, 32};
  o.c_sup = 0.01;
  o.normalize_observations = false;  // the batch's own statistics stay out of the comparison
  ppo::Learner l(Fixed::obs, Fixed::act, 1, o);
  const double before = f.errors(l).first;
  double stats_loss = 0;
  for (int it = 0; it < 40; ++it) stats_loss = l.update(f.batch(l)).imitation_loss;
  const double after = f.errors(l).first;
  INFO("mean |mu - expert| " << before << " -> " << after << ", last imitation loss " << stats_loss);
  CHECK(before == Approx(0.7).margin(0.05));
  CHECK(after < 0.2 * before);
  CHECK(stats_loss < 0.1);
}

TEST_CASE("the imitation term is masked: unlabelled rows and c_sup = 0 do not imitate") {
  ppo::Options o;
  o.hidden = {32, 32};
  o.c_sup = 0.01;
  o.normalize_observations = false;
  {
    // No labels: the policy moves only by PPO on the critic's noise (zero reward), not toward 0.7.
    Fixed f;
    std::fill(f.mask.begin(), f.mask.end(), 0.0);
    ppo::Learner l(Fixed::obs, Fixed::act, 1, o);
    const double before = f.errors(l).second;
    for (int it = 0; it < 40; ++it) CHECK(l.update(f.batch(l)).imitation_loss == 0.0);
    CHECK(f.errors(l).second > 0.9 * before);
  }
  {
    Fixed f;
    o.c_sup = 0.0;
    ppo::Learner l(Fixed::obs, Fixed::act, 1, o);
    const double before = f.errors(l).first;
    for (int it = 0; it < 40; ++it) l.update(f.batch(l));
    CHECK(f.errors(l).first > 0.9 * before);
  }
}

TEST_CASE("the untrained policy's mean is exactly zero (replay), imitation_only learns the labels without PPO") {
  Fixed f;
  ppo::Options o;
  o.hidden = {32, 32};
  o.c_sup = 0.01;
  o.imitation_only = true;
  o.normalize_observations = false;
  ppo::Learner l(Fixed::obs, Fixed::act, 1, o);
  std::vector<double> mu(Fixed::rows * Fixed::act);
  l.act(f.o.data(), Fixed::rows, true, mu.data(), nullptr, nullptr, nullptr);
  for (double m : mu) REQUIRE(m == 0.0);
  // Rewards that would pull the mean the other way (the sampled action's sign) leave it alone.
  for (int it = 0; it < 40; ++it) {
    ppo::Batch b = f.batch(l);
    for (std::size_t i = 0; i < Fixed::rows; ++i) f.r[i] = f.a[i * Fixed::act] < 0 ? 100.0 : -100.0;
    l.update(b);
  }
  CHECK(f.errors(l).first < 0.1);
}

namespace {

// A residual-tracking problem without physics: the targets are a baseline off by `offset` plus
// the cumulative residual (cum += step * a), the reward the tracking error's L1 cost, as the
// environment's hand term. Replay (a = 0) pays the offset at every step; holding cum = -offset
// pays nothing.
struct Integrator {
  static constexpr std::size_t dofs = 4, envs = 8, steps = 32, frames = 100;
  static constexpr double offset = 0.3, step = 20.0 / 60.0;
  std::vector<double> cum = std::vector<double>(envs * dofs, 0.0);
  std::vector<std::size_t> t = std::vector<std::size_t>(envs, 0);
  std::vector<double> o, a, logp, v, r, last, scratch;
  std::vector<uint8_t> done;

  static void observe(const double* c, std::size_t t, double* out) {
    for (std::size_t d = 0; d < dofs; ++d) out[d] = offset + c[d];  // the tracking error
    for (std::size_t d = 0; d < dofs; ++d) out[dofs + d] = c[d];    // the cumulative residual
    out[2 * dofs] = static_cast<double>(frames - t) / frames;  // time left (without it: measured to fail)
  }
  static constexpr std::size_t obs = 2 * dofs + 1;
  static double cost(const double* c) {
    double e = 0;
    for (std::size_t d = 0; d < dofs; ++d) e += std::abs(offset + c[d]);
    return -0.05 * e;
  }
  static void apply(double* c, const double* action) {
    for (std::size_t d = 0; d < dofs; ++d) c[d] += step * std::clamp(action[d], -1.0, 1.0);
  }
  ppo::Batch collect(ppo::Learner& l) {
    const std::size_t rows = steps * envs;
    o.resize(rows * obs), a.resize(rows * dofs), logp.resize(rows), v.resize(rows), r.resize(rows), done.resize(rows);
    last.resize(envs), scratch.resize(envs * dofs);
    std::vector<double> now(envs * obs);
    for (std::size_t k = 0; k < steps; ++k) {
      for (std::size_t n = 0; n < envs; ++n) observe(&cum[n * dofs], t[n], &o[(k * envs + n) * obs]);
      l.act(&o[k * envs * obs], envs, false, &a[k * envs * dofs], nullptr, &logp[k * envs], &v[k * envs]);
      for (std::size_t n = 0; n < envs; ++n) {
        const std::size_t row = k * envs + n;
        apply(&cum[n * dofs], &a[row * dofs]);
        r[row] = cost(&cum[n * dofs]);
        done[row] = ++t[n] == frames;
        if (done[row]) {
          t[n] = 0;
          std::fill(&cum[n * dofs], &cum[n * dofs] + dofs, 0.0);
        }
      }
    }
    for (std::size_t n = 0; n < envs; ++n) observe(&cum[n * dofs], t[n], &now[n * obs]);
    l.act(now.data(), envs, false, scratch.data(), nullptr, nullptr, last.data());
    ppo::Batch b;
    b.steps = steps;
    b.envs = envs;
    b.observations = o.data();
    b.actions = a.data();
    b.log_probs = logp.data();
    b.values = v.data();
    b.rewards = r.data();
    b.last_values = last.data();
    b.dones = done.data();
    return b;
  }
  // The deterministic policy's reward per step over one episode from cum = 0.
  static double evaluate(ppo::Learner& l) {
    double c[dofs] = {0, 0, 0, 0}, ob[obs], act[dofs], total = 0;
    for (std::size_t k = 0; k < frames; ++k) {
      observe(c, k, ob);
      l.act(ob, 1, true, act, nullptr, nullptr, nullptr);
      apply(c, act);
      total += cost(c);
    }
    return total / frames;
  }
};

}  // namespace

TEST_CASE("PPO learns to hold a residual on an integrator (the cumulative residual action without physics)") {
  ppo::Options o;
  o.hidden = {64, 64};
  o.minibatch = 64;
  ppo::Learner l(Integrator::obs, Integrator::dofs, 1, o);
  Integrator env;
  const double before = Integrator::evaluate(l);
  std::vector<double> curve;
  for (int it = 0; it < 150; ++it) {
    l.update(env.collect(l));
    if (it % 15 == 14) curve.push_back(Integrator::evaluate(l));
  }
  std::ostringstream s;
  for (double c : curve) s << " " << c;
  INFO("reward per step: before " << before << ", every 15 iterations:" << s.str());
  CHECK(before == Approx(-0.05 * 0.3 * Integrator::dofs));  // replay pays the offset
  CHECK(curve.back() > 0.2 * before);                         // measured: -0.06 -> -0.003
}

TEST_CASE("the critic warm-up leaves the actor alone for its updates, kl_stop bounds an update's KL") {
  Fixed f;
  for (double& r : f.r) r = 1.0;
  ppo::Options o;
  o.hidden = {16};
  o.c_sup = 0;
  o.init_gain = 1.0;  // a nonzero mean, so that a moving actor shows
  o.critic_warmup = 3;
  o.normalize_observations = false;  // the normaliser moving would move the mean too
  ppo::Learner l(Fixed::obs, Fixed::act, 1, o);
  std::vector<double> before(Fixed::rows * Fixed::act), after(before.size());
  l.act(f.o.data(), Fixed::rows, true, before.data(), nullptr, nullptr, nullptr);
  for (int it = 0; it < 3; ++it) {
    ppo::Batch b = f.batch(l);
    for (std::size_t i = 0; i < Fixed::rows; ++i) f.r[i] = f.a[i * Fixed::act];  // a gradient for the actor
    CHECK(l.update(b).kl == 0.0);
  }
  l.act(f.o.data(), Fixed::rows, true, after.data(), nullptr, nullptr, nullptr);
  CHECK(after == before);
  ppo::Batch b = f.batch(l);
  for (std::size_t i = 0; i < Fixed::rows; ++i) f.r[i] = f.a[i * Fixed::act];
  CHECK(l.update(b).kl > 0.0);  // the fourth update moves it

  // The same large step with and without the stop: the stop ends the update near its bound.
  auto update_kl = [&](double kl_stop) {
    ppo::Options big = o;
    big.critic_warmup = 0;
    big.adaptive_lr = false;
    big.learning_rate = 0.05;
    big.mini_epochs = 20;
    big.minibatch = 16;
    big.kl_stop = kl_stop;
    ppo::Learner k(Fixed::obs, Fixed::act, 1, big);
    ppo::Batch batch = f.batch(k);
    for (std::size_t i = 0; i < Fixed::rows; ++i) f.r[i] = f.a[i * Fixed::act];
    return k.update(batch).kl;
  };
  const double free = update_kl(0), stopped = update_kl(1.5);
  INFO("KL without the stop " << free << ", with it " << stopped);
  CHECK(stopped < free);
}

TEST_CASE("adapt_imitation_steps: the adaptive step follows the KL of a warm-up update that only imitates") {
  // Labels far from the policy, a large step: the imitation term alone moves the actor a lot.
  auto first_two_steps = [](bool adapt) {
    Fixed f;
    ppo::Options o;
    o.hidden = {16};
    o.c_sup = 1.0;
    o.critic_warmup = 5;
    o.learning_rate = 0.01;
    o.kl_target = 1e-4;
    o.adapt_imitation_steps = adapt;
    ppo::Learner l(Fixed::obs, Fixed::act, 1, o);
    const ppo::Stats s = l.update(f.batch(l));
    return std::make_pair(s.kl, l.update(f.batch(l)).learning_rate);
  };
  const auto [kl_kept, lr_kept] = first_two_steps(false);
  const auto [kl_adapted, lr_adapted] = first_two_steps(true);
  INFO("KL of the first update " << kl_kept << " / " << kl_adapted);
  CHECK(kl_kept > 2e-4);                      // far past twice the target...
  CHECK(lr_kept == Approx(0.01));            // ...and the step stays where it was
  CHECK(lr_adapted < 0.01 / 1.5 + 1e-12);   // with the option it falls after each such update
}

TEST_CASE("an annealed sigma goes linearly to sigma_final, then holds, the stats and a resumed learner show it") {
  ppo::Options o = ppo::parse_options({{"sigma", "0.2"}, {"sigma_final", "0.05"}, {"sigma_anneal_updates", "3"}});
  CHECK(ppo::annealed_sigma(o, 0) == Approx(0.2));
  CHECK(ppo::annealed_sigma(o, 1) == Approx(0.15));
  CHECK(ppo::annealed_sigma(o, 3) == Approx(0.05));
  CHECK(ppo::annealed_sigma(o, 30) == Approx(0.05));
  CHECK_THROWS_WITH(ppo::parse_options({{"sigma_anneal_updates", "3"}}), Catch::Contains("sigma_final"));
  CHECK_THROWS_WITH(ppo::parse_options({{"sigma_final", "0.01"}}), Catch::Contains("sigma_anneal_updates"));
  CHECK_THROWS_WITH(ppo::parse_options({{"sigma_anneal_updates", "3"}, {"sigma_final", "0.1"}, {"learned_sigma", "true"}}),
                    Catch::Contains("learned_sigma=false"));
  o.hidden = {8};
  o.minibatch = 16;
  Fixed f;
  ppo::Learner l(Fixed::obs, Fixed::act, 1, o);
  std::vector<double> sigmas;
  for (int k = 0; k < 4; ++k) {
    ppo::Batch batch = f.batch(l);
    l.update(batch);
    sigmas.push_back(l.update(f.batch(l)).sigma);  // after updates 2, 4, 6, 8
  }
  CHECK(sigmas[0] == Approx(0.1));
  CHECK(sigmas[1] == Approx(0.05));
  CHECK(sigmas[3] == Approx(0.05));
  ppo::Learner first(Fixed::obs, Fixed::act, 1, o);
  CHECK(first.update(f.batch(first)).sigma == Approx(0.15));
  ppo::Learner resumed(Fixed::obs, Fixed::act, 2, o);  // mid-anneal: it goes on from update 1
  resumed.load(first.save());
  CHECK(resumed.update(f.batch(resumed)).sigma == Approx(0.1));
}

TEST_CASE("two ranks of two worlds each learn what one learner learns from all four worlds") {
  constexpr std::size_t obs = 5, act = 3, steps = 6, envs = 4, half = envs / 2;
  ppo::Options o;
  o.hidden = {16, 16};
  o.minibatch = 7;  // minibatches that split unevenly over the ranks
  o.mini_epochs = 3;
  o.c_sup = 0.01;
  o.sigma = 0.2;
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  const auto draw = [&](std::size_t n) {
    std::vector<double> v(n);
    for (double& x : v) x = normal(rng);
    return v;
  };
  const std::vector<double> observations = draw(steps * envs * obs), rewards = draw(steps * envs),
                            expert = draw(steps * envs * act), last = draw(envs);
  std::vector<double> mask(steps * envs);
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = i % 3 == 0 ? 1.0 : 0.0;
  std::vector<uint8_t> dones(steps * envs, 0);
  dones[2 * envs + 1] = dones[4 * envs + 3] = 1;

  // The rows of worlds [first, first + count) of every step.
  const auto worlds = [&](const std::vector<double>& all, std::size_t width, std::size_t first, std::size_t count) {
    std::vector<double> out;
    for (std::size_t t = 0; t < steps; ++t)
      out.insert(out.end(), all.begin() + static_cast<long>((t * envs + first) * width),
                 all.begin() + static_cast<long>((t * envs + first + count) * width));
    return out;
  };
  // A rollout of `count` worlds acted by `learner` (sampled actions) and its update.
  struct Rollout {
    std::vector<double> observations, actions, log_probs, values, rewards, last, expert, mask;
    std::vector<uint8_t> dones;
    ppo::Stats update(ppo::Learner& l, std::size_t count) {
      const std::size_t rows = observations.size() / obs;
      actions.resize(rows * act);
      log_probs.resize(rows);
      values.resize(rows);
      for (std::size_t t = 0; t < steps; ++t)
        l.act(&observations[t * count * obs], count, false, &actions[t * count * act], nullptr, &log_probs[t * count],
              &values[t * count]);
      ppo::Batch b;
      b.steps = steps;
      b.envs = count;
      b.observations = observations.data();
      b.actions = actions.data();
      b.log_probs = log_probs.data();
      b.values = values.data();
      b.rewards = rewards.data();
      b.dones = dones.data();
      b.last_values = last.data();
      b.expert_actions = expert.data();
      b.expert_mask = mask.data();
      return l.update(b);
    }
  };
  const auto rollout = [&](std::size_t first, std::size_t count) {
    Rollout r;
    r.observations = worlds(observations, obs, first, count);
    r.rewards = worlds(rewards, 1, first, count);
    r.expert = worlds(expert, act, first, count);
    r.mask = worlds(mask, 1, first, count);
    r.last.assign(last.begin() + static_cast<long>(first), last.begin() + static_cast<long>(first + count));
    for (std::size_t t = 0; t < steps; ++t)
      r.dones.insert(r.dones.end(), dones.begin() + static_cast<long>(t * envs + first),
                     dones.begin() + static_cast<long>(t * envs + first + count));
    return r;
  };

  ppo::Learner alone(obs, act, 9, o);
  Rollout whole = rollout(0, envs);
  std::vector<ppo::Stats> alone_stats;
  for (int update = 0; update < 3; ++update) alone_stats.push_back(whole.update(alone, envs));

  dt::sdk::testing::ThreadRanks pair(2);
  std::vector<std::unique_ptr<ppo::Learner>> ranks;
  for (std::size_t r = 0; r < 2; ++r) {
    ppo::Group g;
    g.rank = r;
    g.ranks = 2;
    g.sum = [&pair, r](double* v, std::size_t n) { pair.sum(r, v, n); };
    ranks.push_back(std::make_unique<ppo::Learner>(obs, act, 9, o, g));
  }
  Rollout parts[2] = {rollout(0, half), rollout(half, half)};
  std::vector<ppo::Stats> rank_stats[2];
  std::thread other([&] {
    for (int update = 0; update < 3; ++update) rank_stats[1].push_back(parts[1].update(*ranks[1], half));
  });
  for (int update = 0; update < 3; ++update) rank_stats[0].push_back(parts[0].update(*ranks[0], half));
  other.join();

  // The sampled actions of the last rollout: the group's noise, rank by rank.
  for (std::size_t r = 0; r < 2; ++r) {
    const std::vector<double> expected = worlds(whole.actions, act, r * half, half);
    for (std::size_t i = 0; i < expected.size(); ++i) CHECK(parts[r].actions[i] == Approx(expected[i]).margin(1e-5));
  }
  for (std::size_t u = 0; u < 3; ++u)
    for (std::size_t r = 0; r < 2; ++r) {
      CHECK(rank_stats[r][u].policy_loss == Approx(alone_stats[u].policy_loss).margin(1e-6));
      CHECK(rank_stats[r][u].value_loss == Approx(alone_stats[u].value_loss).epsilon(1e-5));
      CHECK(rank_stats[r][u].imitation_loss == Approx(alone_stats[u].imitation_loss).epsilon(1e-5));
      CHECK(rank_stats[r][u].kl == Approx(alone_stats[u].kl).margin(1e-7));
      CHECK(rank_stats[r][u].learning_rate == alone_stats[u].learning_rate);
    }
  // The same parameters: the same deterministic actions and values on every rank.
  std::vector<double> a0(envs * act), a1(envs * act), a(envs * act), v0(envs), v1(envs), v(envs);
  alone.act(observations.data(), envs, true, a.data(), nullptr, nullptr, v.data());
  ranks[0]->act(observations.data(), envs, true, a0.data(), nullptr, nullptr, v0.data());
  ranks[1]->act(observations.data(), envs, true, a1.data(), nullptr, nullptr, v1.data());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a0[i] == a1[i]);
    CHECK(a0[i] == Approx(a[i]).margin(1e-5));
  }
  for (std::size_t i = 0; i < v.size(); ++i) CHECK(v0[i] == Approx(v[i]).epsilon(1e-4));
}

TEST_CASE("a group refuses the overlapped update") {
  ppo::Options o;
  o.overlap = true;
  ppo::Group g;
  g.ranks = 2;
  g.sum = [](double*, std::size_t) {};
  CHECK_THROWS_WITH(ppo::Learner(4, 2, 1, o, g), Catch::Contains("option 'overlap': not across ranks"));
}

TEST_CASE("the critic on its own thread gives the same updates, bit for bit") {
  Fixed f;
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (double& x : f.r) x = g(rng);
  for (std::size_t i = 0; i < Fixed::rows; i += 2) f.mask[i] = 0.0;
  ppo::Options o;
  o.hidden = {16, 8};
  o.minibatch = 32;
  o.c_sup = 0.01;
  o.sigma = 0.2;
  o.learned_sigma = true;
  o.entropy_coef = 0.01;
  std::vector<std::vector<double>> means, values;
  std::vector<std::vector<ppo::Stats>> stats(2);
  for (const bool threaded : {false, true}) {
    o.critic_thread = threaded;
    ppo::Learner l(Fixed::obs, Fixed::act, 3, o);
    for (int u = 0; u < 3; ++u) stats[threaded].push_back(l.update(f.batch(l)));
    std::vector<double> mu(Fixed::rows * Fixed::act), v(Fixed::rows);
    l.act(f.o.data(), Fixed::rows, true, mu.data(), nullptr, nullptr, v.data());
    means.push_back(mu);
    values.push_back(v);
  }
  CHECK(means[0] == means[1]);
  CHECK(values[0] == values[1]);
  for (int u = 0; u < 3; ++u) {
    CHECK(stats[0][u].policy_loss == stats[1][u].policy_loss);
    CHECK(stats[0][u].value_loss == stats[1][u].value_loss);
    CHECK(stats[0][u].imitation_loss == stats[1][u].imitation_loss);
    CHECK(stats[0][u].kl == stats[1][u].kl);
    CHECK(stats[0][u].sigma == stats[1][u].sigma);
  }
  // The updates moved the policy: the comparison is not between two untrained learners.
  CHECK(stats[0][2].sigma != Approx(0.2).epsilon(1e-6));
  CHECK(std::any_of(means[0].begin(), means[0].end(), [](double m) { return m != 0.0; }));
}
