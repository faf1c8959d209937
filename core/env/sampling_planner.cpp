#include "core/env/sampling_planner.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/task/finger_offset.hpp"

namespace dt {
namespace {

// Perturbations of the plan for candidates 1..N-1 (candidate 0 keeps the plan): independent per
// step, or drawn at `knots` points over the horizon and linear in between, so a candidate commits
// to a direction (a squeeze, a push) for long enough to see its effect.
void draw_noise(std::vector<double>& noise, std::size_t N, std::size_t H, std::size_t D, unsigned knots, double sigma,
                std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, sigma);
  std::fill(noise.begin(), noise.begin() + static_cast<long>(H * D), 0.0);
  if (knots == 0) {
    for (std::size_t i = H * D; i < N * H * D; ++i) noise[i] = gauss(rng);
    return;
  }
  const std::size_t K = std::min<std::size_t>(knots, H);
  std::vector<double> at(K * D);
  for (std::size_t k = 1; k < N; ++k) {
    for (double& v : at) v = gauss(rng);
    for (std::size_t h = 0; h < H; ++h) {
      const double x = K > 1 && H > 1 ? static_cast<double>(h) * static_cast<double>(K - 1) / static_cast<double>(H - 1) : 0.0;
      const std::size_t lo = std::min(static_cast<std::size_t>(x), K - 1), hi = std::min(lo + 1, K - 1);
      const double w = x - static_cast<double>(lo);
      for (std::size_t d = 0; d < D; ++d)
        noise[(k * H + h) * D + d] = (1 - w) * at[lo * D + d] + w * at[hi * D + d];
    }
  }
}

}  // namespace

SamplingPlanner::SamplingPlanner(const TrackConfig& config, const ControlStep& step, unsigned substeps,
                                 std::size_t dofs, std::size_t fingertips)
    : c_(config),
      step_(step),
      substeps_(substeps),
      D_(dofs),
      N_(config.samples),
      H_(config.horizon),
      tips_(fingertips),
      R_(1 + config.robust_draws),
      plan_(H_ * D_, 0.0),
      noise_(N_ * H_ * D_, 0.0),
      returns_(N_ * R_, 0.0),
      weights_(N_, 0.0),
      offset_baselines_((R_ - 1) * (H_ + 1) * D_, 0.0),
      arena_(static_cast<int>(std::max(1u, config.threads))) {}

std::vector<Rollout>& SamplingPlanner::candidates(PhysicsModel& model) {
  std::vector<Rollout>& c = candidates_[&model];
  while (c.size() < N_ * R_) c.emplace_back(model.create_world(), D_, model.body_count(), tips_);
  return c;
}

void SamplingPlanner::refine(PhysicsModel& model, const std::vector<double>& saved, const double* cum,
                             const Reference& ref, const double* baseline, std::size_t t, std::mt19937_64& rng) {
  std::vector<Rollout>& worlds = candidates(model);
  const std::size_t steps = std::min(H_, ref.frames() - 1 - t);
  // Draw 0 rolls out on the baseline itself; draw j > 0 on its frames t .. t + steps with finger
  // offsets, drawn once per call so that every candidate meets the same ones.
  const auto baseline_of = [&](std::size_t j) {
    return j == 0 ? baseline + t * D_ : &offset_baselines_[(j - 1) * (H_ + 1) * D_];
  };
  for (std::size_t j = 1; j < R_; ++j) {
    double* b = &offset_baselines_[(j - 1) * (H_ + 1) * D_];
    std::copy(baseline + t * D_, baseline + (t + steps + 1) * D_, b);
    offset_fingers(b, steps + 1, D_, c_.robust_offset, rng);
  }
  for (unsigned pass = 0; pass < c_.refinements; ++pass) {
    draw_noise(noise_, N_, H_, D_, c_.knots, c_.noise, rng);
    arena_.execute([&] {
      oneapi::tbb::parallel_for(std::size_t{0}, N_ * R_, [&](std::size_t i) {
        const std::size_t k = i / R_, j = i % R_;
        const double* b = baseline_of(j);
        Rollout& r = worlds[i];
        r.world->restore(saved);
        std::copy(cum, cum + D_, r.cum.begin());
        double total = 0;
        for (std::size_t h = 0; h < steps; ++h) {
          double effort = 0;
          for (std::size_t d = 0; d < D_; ++d) {
            r.action[d] = std::clamp(plan_[h * D_ + d] + noise_[(k * H_ + h) * D_ + d], -1.0, 1.0);
            effort += r.action[d] * r.action[d];
          }
          // The control cost: the residual integrates every action, so an action that buys
          // nothing is drift that loosens the grasp.
          total += r.advance_on(step_, ref, b + (h + 1) * D_, t + h).total() -
                   c_.action_cost * effort / static_cast<double>(D_);
        }
        returns_[i] = total;
      });
    });
    physics_steps_ += static_cast<long>(N_ * R_ * steps * substeps_);
    for (std::size_t k = 0; k < N_; ++k) {  // each candidate's score: the mean over its draws
      double sum = 0;
      for (std::size_t j = 0; j < R_; ++j) sum += returns_[k * R_ + j];
      returns_[k] = sum / static_cast<double>(R_);
    }
    // Softmax over the returns, relative to their spread.
    const double best = *std::max_element(returns_.begin(), returns_.begin() + static_cast<long>(N_));
    const double worst = *std::min_element(returns_.begin(), returns_.begin() + static_cast<long>(N_));
    const double scale = c_.temperature * std::max(best - worst, 1e-9);
    double sum = 0;
    for (std::size_t k = 0; k < N_; ++k) sum += weights_[k] = std::exp((returns_[k] - best) / scale);
    for (std::size_t i = 0; i < H_ * D_; ++i) {
      double v = 0;
      for (std::size_t k = 0; k < N_; ++k) v += weights_[k] * std::clamp(plan_[i] + noise_[k * H_ * D_ + i], -1.0, 1.0);
      plan_[i] = v / sum;
    }
  }
}

void SamplingPlanner::shift() {
  std::rotate(plan_.begin(), plan_.begin() + static_cast<long>(D_), plan_.end());
  std::fill(plan_.end() - static_cast<long>(D_), plan_.end(), 0.0);
}

void SamplingPlanner::clear() { std::fill(plan_.begin(), plan_.end(), 0.0); }

void SamplingPlanner::set_plan(const std::vector<double>& plan) {
  if (plan.size() != plan_.size())
    throw std::invalid_argument("a plan of " + std::to_string(plan.size()) + " values, the planner's has " +
                                std::to_string(plan_.size()));
  std::copy(plan.begin(), plan.end(), plan_.begin());
}

}  // namespace dt
