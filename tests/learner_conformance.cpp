// The learner conformance suite. Written against the learner vtable (through core's adapter),
// never against one learner: it runs for the plugin named by DEXTRACK_TEST_LEARNER with its
// default options. A tiny task with a known optimum must be solved in seconds; seeding, save and
// load, refusal of bad state and bad options, and the use of expert actions are checked.
#include <catch2/catch.hpp>

#include <dextrack/testing/thread_ranks.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <thread>
#include <vector>

#include "core/adapters/learner.hpp"
#include "core/common/error.hpp"
#include "test_support.hpp"

namespace {

constexpr std::size_t kObs = 4, kAct = 2, kEnvs = 64, kSteps = 8, kRows = kEnvs * kSteps;

std::shared_ptr<const dt::Plugin> plugin() {
  const char* name = std::getenv("DEXTRACK_TEST_LEARNER");
  return dt::test::host().get(name ? name : "dextrack.learner.ppo_il", DT_KIND_LEARNER);
}

std::unique_ptr<dt::Learner> make(uint64_t seed, const dt::LearnerOptions& options = {}) {
  return std::make_unique<dt::Learner>(plugin(), kObs, kAct, seed, options);
}

// The bandit: observations uniform in [-1, 1]^4, the best action (0.5 o0, -0.5 o1), reward
// -|clamp(a) - a*|^2, every step an episode of its own.
void optimum(const double* o, double* a) {
  a[0] = 0.5 * o[0];
  a[1] = -0.5 * o[1];
}

struct Rollout {
  std::vector<double> obs = std::vector<double>(kRows * kObs), act = std::vector<double>(kRows * kAct),
                      logp = std::vector<double>(kRows), value = std::vector<double>(kRows),
                      reward = std::vector<double>(kRows), last = std::vector<double>(kEnvs),
                      expert = std::vector<double>(kRows * kAct), mask = std::vector<double>(kRows, 1.0);
  std::vector<uint8_t> done = std::vector<uint8_t>(kRows, 1);

  dt::RolloutBatch batch(bool supervised) const {
    dt::RolloutBatch b;
    b.steps = kSteps;
    b.envs = kEnvs;
    b.observations = obs.data();
    b.actions = act.data();
    b.log_probs = logp.data();
    b.values = value.data();
    b.rewards = reward.data();
    b.dones = done.data();
    b.last_values = last.data();
    if (supervised) {
      b.expert_actions = expert.data();
      b.expert_mask = mask.data();
    }
    return b;
  }
};

void sample_observations(std::mt19937& rng, double* obs, std::size_t rows) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < rows * kObs; ++i) obs[i] = u(rng);
}

// Mean |mu(o) - a*(o)| over a fixed test set.
double bandit_error(dt::Learner& l) {
  std::mt19937 rng(99);
  std::vector<double> obs(256 * kObs), act(256 * kAct);
  sample_observations(rng, obs.data(), 256);
  l.act(obs.data(), 256, true, act.data());
  double e = 0;
  for (std::size_t i = 0; i < 256; ++i) {
    double best[kAct];
    optimum(&obs[i * kObs], best);
    for (std::size_t d = 0; d < kAct; ++d) e += std::abs(act[i * kAct + d] - best[d]);
  }
  return e / (256 * kAct);
}

void collect(dt::Learner& l, std::mt19937& rng, Rollout& r) {
  sample_observations(rng, r.obs.data(), kRows);
  l.act(r.obs.data(), kRows, false, r.act.data(), nullptr, r.logp.data(), r.value.data());
  for (std::size_t i = 0; i < kRows; ++i) {
    double best[kAct], cost = 0;
    optimum(&r.obs[i * kObs], best);
    for (std::size_t d = 0; d < kAct; ++d) cost += std::pow(std::clamp(r.act[i * kAct + d], -1.0, 1.0) - best[d], 2);
    r.reward[i] = -cost;
  }
  std::fill(r.last.begin(), r.last.end(), 0.0);
}

}  // namespace

TEST_CASE("a learner solves a contextual bandit with a known optimum by reinforcement alone") {
  auto l = make(1);
  std::mt19937 rng(1);
  Rollout r;
  const double before = bandit_error(*l);
  double after = before;
  for (int it = 0; it < 200 && after > 0.05; ++it) {
    collect(*l, rng, r);
    const dt_learner_stats s = l->update(r.batch(false));
    REQUIRE(std::isfinite(s.policy_loss));
    REQUIRE(std::isfinite(s.value_loss));
    if (it % 10 == 9) after = bandit_error(*l);
  }
  INFO("mean |mu - a*| before " << before << ", after " << after);
  CHECK(before > 0.2);
  CHECK(after < 0.05);
}

TEST_CASE("a learner is deterministic for a seed") {
  auto a = make(7), b = make(7), c = make(8);
  std::mt19937 rng(3);
  std::vector<double> obs(16 * kObs), xa(16 * kAct), xb(16 * kAct), xc(16 * kAct);
  sample_observations(rng, obs.data(), 16);
  a->act(obs.data(), 16, false, xa.data());
  b->act(obs.data(), 16, false, xb.data());
  c->act(obs.data(), 16, false, xc.data());
  CHECK(xa == xb);
  CHECK(xa != xc);
}

TEST_CASE("a saved learner loads back bit for bit and continues identically") {
  auto a = make(5);
  std::mt19937 rng(5);
  Rollout r;
  for (int it = 0; it < 3; ++it) {
    collect(*a, rng, r);
    a->update(r.batch(false));
  }
  const std::string bytes = a->save();
  auto b = make(6);  // another seed: everything must come from the saved state
  b->load(bytes);
  std::vector<double> obs(32 * kObs), ma(32 * kAct), mb(32 * kAct), va(32), vb(32), sa(32 * kAct), sb(32 * kAct);
  sample_observations(rng, obs.data(), 32);
  a->act(obs.data(), 32, true, ma.data(), nullptr, nullptr, va.data());
  b->act(obs.data(), 32, true, mb.data(), nullptr, nullptr, vb.data());
  CHECK(ma == mb);
  CHECK(va == vb);
  a->act(obs.data(), 32, false, sa.data());  // the random generator was saved too
  b->act(obs.data(), 32, false, sb.data());
  CHECK(sa == sb);
  // One more identical update on both keeps them identical.
  collect(*a, rng, r);
  Rollout r2 = r;
  b->act(r2.obs.data(), kRows, false, r2.act.data(), nullptr, r2.logp.data(), r2.value.data());  // same draws
  CHECK(r2.act == r.act);
  a->update(r.batch(false));
  b->update(r2.batch(false));
  a->act(obs.data(), 32, true, ma.data());
  b->act(obs.data(), 32, true, mb.data());
  CHECK(ma == mb);
}

TEST_CASE("a learner refuses state that is not its own") {
  auto a = make(1);
  const std::string good = a->save();
  CHECK_THROWS_AS(a->load("not a checkpoint at all"), dt::PluginError);
  CHECK_THROWS_AS(a->load(good.substr(0, good.size() / 2)), dt::PluginError);
  auto other = std::make_unique<dt::Learner>(plugin(), kObs + 1, kAct, 1, dt::LearnerOptions{});
  try {
    other->load(good);
    FAIL("a state of other dimensions was accepted");
  } catch (const dt::PluginError& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).find("load") != std::string::npos);
  }
}

TEST_CASE("a learner refuses an unknown option by name") {
  try {
    make(1, {{"no_such_option", "1"}});
    FAIL("an unknown option was accepted");
  } catch (const dt::PluginError& e) {
    CHECK(std::string(e.what()).find("no_such_option") != std::string::npos);
  }
}

TEST_CASE("a learner that exports refuses a format it lacks as unsupported, one that does not says so") {
  auto a = make(1);
  try {
    (void)a->export_policy("no-such-format");
    FAIL("an unknown export format was accepted");
  } catch (const dt::PluginError& e) {
    INFO(e.what());
    CHECK(e.status() == DT_ERROR_UNSUPPORTED);
  }
  if (!plugin()->has(DT_LEARNER_CAP_EXPORT)) WARN(plugin()->name << " has no capability export");
}

TEST_CASE("a learner imitates expert actions where the mask allows, and only there") {
  // Zero reward: only the expert labels pull the policy toward a*; without labels it drifts on
  // its critic's noise at most.
  auto supervised = make(2), masked = make(2);
  std::mt19937 rng(2);
  Rollout r;
  sample_observations(rng, r.obs.data(), kRows);
  for (std::size_t i = 0; i < kRows; ++i) optimum(&r.obs[i * kObs], &r.expert[i * kAct]);
  std::fill(r.reward.begin(), r.reward.end(), 0.0);
  const double before = bandit_error(*supervised);
  for (int it = 0; it < 30; ++it) {
    supervised->act(r.obs.data(), kRows, false, r.act.data(), nullptr, r.logp.data(), r.value.data());
    supervised->update(r.batch(true));
  }
  Rollout unlabelled = r;
  std::fill(unlabelled.mask.begin(), unlabelled.mask.end(), 0.0);
  for (int it = 0; it < 30; ++it) {
    masked->act(unlabelled.obs.data(), kRows, false, unlabelled.act.data(), nullptr, unlabelled.logp.data(),
                unlabelled.value.data());
    masked->update(unlabelled.batch(true));
  }
  const double after = bandit_error(*supervised), untouched = bandit_error(*masked);
  INFO("error before " << before << ", supervised " << after << ", all masked " << untouched);
  CHECK(after < 0.5 * before);
  CHECK(untouched > 0.9 * before);
}

namespace {

// Two ranks in one process, one thread each (the SDK's test group), as the host's collective.
class PairRank : public dt::Collective {
 public:
  PairRank(dt::sdk::testing::ThreadRanks& pair, unsigned rank) : pair_(pair), rank_(rank) {}
  unsigned rank() const override { return rank_; }
  unsigned ranks() const override { return 2; }
  void sum(double* values, std::size_t count) const override { pair_.sum(rank_, values, count); }
  void barrier() const override { pair_.barrier(); }

 private:
  dt::sdk::testing::ThreadRanks& pair_;
  unsigned rank_;
};

// The bandit's rollout of worlds [first, first + count) of `all`'s kEnvs, acted step by step.
Rollout part_of(const Rollout& all, std::size_t first, std::size_t count) {
  Rollout p;
  p.obs.clear();
  for (std::size_t t = 0; t < kSteps; ++t)
    p.obs.insert(p.obs.end(), all.obs.begin() + static_cast<long>((t * kEnvs + first) * kObs),
                 all.obs.begin() + static_cast<long>((t * kEnvs + first + count) * kObs));
  const std::size_t rows = kSteps * count;
  p.act.resize(rows * kAct);
  p.logp.resize(rows);
  p.value.resize(rows);
  p.reward.resize(rows);
  p.last.assign(count, 0.0);
  p.expert.assign(rows * kAct, 0.0);
  p.mask.assign(rows, 1.0);
  p.done.assign(rows, 1);
  return p;
}

void act_and_reward(dt::Learner& l, Rollout& r, std::size_t count) {
  for (std::size_t t = 0; t < kSteps; ++t)
    l.act(&r.obs[t * count * kObs], count, false, &r.act[t * count * kAct], nullptr, &r.logp[t * count],
          &r.value[t * count]);
  for (std::size_t i = 0; i < kSteps * count; ++i) {
    double best[kAct], cost = 0;
    optimum(&r.obs[i * kObs], best);
    for (std::size_t d = 0; d < kAct; ++d) cost += std::pow(std::clamp(r.act[i * kAct + d], -1.0, 1.0) - best[d], 2);
    r.reward[i] = -cost;
  }
}

dt::RolloutBatch batch_of(const Rollout& r, std::size_t count) {
  dt::RolloutBatch b = r.batch(false);
  b.envs = count;
  return b;
}

}  // namespace

TEST_CASE("a learner with capability collective learns on two ranks what it learns alone on their worlds") {
  constexpr std::size_t half = kEnvs / 2;
  dt::sdk::testing::ThreadRanks pair(2);
  const PairRank rank0(pair, 0), rank1(pair, 1);
  if (!plugin()->has(DT_LEARNER_CAP_COLLECTIVE)) {  // the host refuses to make it learn across ranks
    WARN(plugin()->name << " has no capability collective");
    CHECK_THROWS_WITH(dt::Learner(plugin(), kObs, kAct, 1, {}, &rank0), Catch::Contains("capability collective"));
    return;
  }
  auto alone = make(4);
  dt::Learner first(plugin(), kObs, kAct, 4, {}, &rank0), second(plugin(), kObs, kAct, 4, {}, &rank1);
  std::mt19937 rng(6);
  Rollout all;
  for (int update = 0; update < 3; ++update) {
    sample_observations(rng, all.obs.data(), kRows);
    act_and_reward(*alone, all, kEnvs);
    Rollout parts[2] = {part_of(all, 0, half), part_of(all, half, half)};
    std::thread other([&] {
      act_and_reward(second, parts[1], half);
      second.update(batch_of(parts[1], half));
    });
    act_and_reward(first, parts[0], half);
    const dt_learner_stats s = first.update(batch_of(parts[0], half));
    other.join();
    const dt_learner_stats s_alone = alone->update(all.batch(false));
    // The sampled actions: the group's noise, rank by rank.
    for (std::size_t r = 0; r < 2; ++r)
      for (std::size_t t = 0; t < kSteps; ++t)
        for (std::size_t i = 0; i < half * kAct; ++i)
          CHECK(parts[r].act[t * half * kAct + i] ==
                Approx(all.act[(t * kEnvs + r * half) * kAct + i]).margin(1e-5));
    CHECK(s.policy_loss == Approx(s_alone.policy_loss).margin(1e-5));
    CHECK(s.value_loss == Approx(s_alone.value_loss).epsilon(1e-4));
  }
  // The same parameters on both ranks, and those of the learner alone.
  CHECK(bandit_error(first) == bandit_error(second));
  CHECK(bandit_error(first) == Approx(bandit_error(*alone)).epsilon(1e-4));
}
