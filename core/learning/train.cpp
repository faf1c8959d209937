#include "core/learning/train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <random>
#include <sstream>

#include "core/common/atomic_file.hpp"
#include "core/common/build_info.hpp"
#include "core/common/error.hpp"
#include "core/common/log.hpp"
#include "core/common/progress.hpp"
#include "core/common/statistics.hpp"
#include "core/data/tensorboard.hpp"
#include "core/env/sampling_planner.hpp"
#include "core/env/tracking_env.hpp"
#include "core/setup/experiment_references.hpp"
#include "core/setup/provenance.hpp"

namespace dt {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

const char* kCsvHeader =
    "iteration,transitions,wall_s,transitions_per_s,env_s,learner_s,mean_reward,episodes,episode_reward,"
    "episode_success,policy_loss,value_loss,imitation_loss,kl,learning_rate,sigma,val_success,val_T_err_cm,val_reward,"
    "unix_time,seed,dextrack,commit,plugins";

// The curves TensorBoard shows, by train.csv column.
const std::pair<const char*, const char*> kScalarTags[] = {
    {"mean_reward", "rollout/reward_per_step"},   {"episode_reward", "rollout/episode_reward"},
    {"episode_success", "rollout/success"},       {"episodes", "rollout/episodes"},
    {"policy_loss", "loss/policy"},               {"value_loss", "loss/value"},
    {"imitation_loss", "loss/imitation"},         {"kl", "train/kl"},
    {"learning_rate", "train/learning_rate"},     {"sigma", "train/sigma"},
    {"val_success", "validation/success"},        {"val_T_err_cm", "validation/T_err_cm"},
    {"val_reward", "validation/reward_per_step"}, {"transitions_per_s", "throughput/transitions_per_s"},
    {"env_s", "time/env_s"},                      {"learner_s", "time/learner_s"}};

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

// The event file of train.csv's rows: rebuilt whole from them, so a resumed run's curves are the
// csv's (rows past the last checkpoint are dropped from both).
std::string tensorboard_events(const std::vector<std::string>& rows) {
  const std::vector<std::string> names = split_csv(kCsvHeader);
  const auto column = [&](const char* name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  const std::size_t step_at = column("transitions"), time_at = column("unix_time"), wall_at = column("wall_s");
  std::vector<std::vector<std::string>> cells;
  for (const std::string& r : rows) cells.push_back(split_csv(r));
  const double start = cells.empty() || cells[0].size() != names.size() ? unix_now() : std::stod(cells[0][time_at]) - std::stod(cells[0][wall_at]);
  EventFile events(start);
  for (const auto& row : cells) {
    if (row.size() != names.size()) continue;  // a row of an older train.csv, resumed
    for (const auto& [name, tag] : kScalarTags) {
      const double v = std::stod(row[column(name)]);
      if (std::isfinite(v))
        events.scalar(std::stoll(row[step_at]), std::stod(row[time_at]), tag, static_cast<float>(v));
    }
  }
  return events.bytes();
}

// A validation: the deterministic policy on each validation reference from its first frame.
struct Validation {
  double success = 0;        // first threshold, %
  double translation = 0;    // median T_err (m)
  double reward = 0;         // mean reward per step over the sequences (early endings charged)
};

// Across ranks, each evaluates its share of the sequences (i mod R) and every rank gets the whole
// validation (a collective call: every rank validates at the same iterations).
Validation validate(const Experiment& e, const ReferenceSet& refs, const std::vector<const Reference*>& sequences,
                    Learner& learner, const Baselines* baselines, const Collective* group) {
  const std::size_t n = sequences.size();
  std::vector<const Reference*> share;
  std::map<std::string, std::size_t> index;
  for (std::size_t i = rank_of(group); i < n; i += ranks_of(group)) share.push_back(sequences[i]), index[sequences[i]->name] = i;
  // Per sequence: success at the first threshold, T_err, episode reward, frames.
  std::vector<double> rows(4 * n, 0.0);
  if (!share.empty()) {
    PolicyController controller(learner);
    for (const SequenceMetrics& m : evaluate(e, refs, share, controller, false, false, baselines).sequences) {
      const std::size_t i = index.at(m.name);
      rows[4 * i] = !m.success.empty() && m.success[0] ? 1.0 : 0.0;
      rows[4 * i + 1] = m.translation_error;
      rows[4 * i + 2] = m.episode_reward;
      rows[4 * i + 3] = static_cast<double>(m.frames);
    }
  }
  sum_over(group, rows.data(), rows.size());
  Validation v;
  std::vector<double> translation;
  double successes = 0, reward = 0, frames = 0;
  for (std::size_t i = 0; i < n; ++i) {
    successes += rows[4 * i];
    translation.push_back(rows[4 * i + 1]);
    reward += rows[4 * i + 2];
    frames += rows[4 * i + 3];
  }
  v.success = n ? 100.0 * successes / static_cast<double>(n) : 0.0;
  v.translation = median(translation);
  v.reward = frames > 0 ? reward / frames : 0.0;
  return v;
}

void keep_best(const Validation& v, TrainResult& result) {
  result.best_success = v.success;
  result.best_translation_error = v.translation;
  result.best_reward = v.reward;
}

std::vector<std::string> read_csv_rows(const std::string& path, unsigned up_to_iteration) {
  std::vector<std::string> rows;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return rows;  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const unsigned it = static_cast<unsigned>(std::stoul(line.substr(0, line.find(','))));
    if (it <= up_to_iteration) rows.push_back(line);
  }
  return rows;
}

std::string csv_text(const std::vector<std::string>& rows) {
  std::string out = std::string(kCsvHeader) + "\n";
  for (const auto& r : rows) out += r + "\n";
  return out;
}

}  // namespace

bool better_validation(const std::string& select_by, double success, double translation_error, double reward,
                       const TrainResult& best) {
  if (select_by == "reward") return std::isfinite(reward) && reward > best.best_reward;
  return success > best.best_success ||
         (success == best.best_success && translation_error < best.best_translation_error);
}

bool train_csv_text_column(const std::string& name) {
  return name == "dextrack" || name == "commit" || name == "plugins";
}

std::unique_ptr<Learner> make_learner(const Experiment& e, std::size_t observation_dim, std::size_t dofs,
                                      const Collective* group) {
  require_learner(e);
  try {
    return std::make_unique<Learner>(e.learner, observation_dim, dofs, e.config.learner.seed, e.config.learner.options,
                                     group);
  } catch (const PluginError& error) {
    throw ConfigError(e.config.where("learner.options") + ": " + error.what());
  }
}

std::size_t worlds_per_rank(const EnvConfig& env, const ConfigSource& source, const Collective* group) {
  const std::size_t worlds = env.worlds, ranks = ranks_of(group);
  if (worlds % ranks != 0)
    throw ConfigError(source.where("env.worlds") + ": " + std::to_string(worlds) + " worlds do not split over " +
                      std::to_string(ranks) + " ranks (each rank steps env.worlds / ranks of them); use a multiple of " +
                      std::to_string(ranks));
  return worlds / ranks;
}

std::vector<const Reference*> training_references(const TrainConfig& c, const ConfigSource& source,
                                                  const ReferenceSet& refs) {
  std::vector<const Reference*> out = sequences_named(refs, c.sequences, source.where("train.sequences"));
  if (out.empty()) out = refs.split(c.split);
  if (out.empty()) throw ConfigError(source.where("train.split") + ": no sequence in split '" + c.split + "' of " + refs.origin());
  if (c.mode == "tracker") out.resize(1);
  return out;
}

std::vector<const Reference*> validation_references(const TrainConfig& c, const ConfigSource& source,
                                                    const ReferenceSet& refs) {
  std::vector<const Reference*> out = refs.split(c.validation_split);
  if (out.empty())
    throw ConfigError(source.where("train.validation_split") + ": no sequence in split '" + c.validation_split + "'");
  if (out.size() > c.validation_count) out.resize(c.validation_count);
  return out;
}

namespace {

// Which training references a demonstration supervises: those whose demonstration passes
// train.demonstration_threshold and fits the hand.
std::map<const Reference*, const Demonstration*> supervised_references(const TrainConfig& train, const TrainRun& run,
                                                                       std::size_t dofs) {
  std::map<const Reference*, const Demonstration*> supervised;
  if (!run.demonstrations) return supervised;
  for (const Reference* r : run.references) {
    auto it = run.demonstrations->by_reference.find(r->name);
    if (it != run.demonstrations->by_reference.end() &&
        it->second.episode_reward >= train.demonstration_threshold && it->second.dofs == dofs)
      supervised[r] = &it->second;
  }
  return supervised;
}

// One iteration's rollout: train.horizon steps of every world, acted by the learner's sampling
// policy, with the expert label of each row on a demonstrated reference; a world whose episode
// ends starts another at once.
class RolloutCollector {
 public:
  struct Totals {
    double reward = 0, episode_reward = 0;  // sums over rows and over the episodes that ended
    int episodes = 0, successes = 0;
    double env_s = 0, learner_s = 0;
  };

  RolloutCollector(const Experiment& e, const TrainRun& run, TrackingEnv& env,
                   std::map<const Reference*, const Demonstration*> supervised, unsigned start_iteration)
      : e_(e),
        run_(run),
        env_(env),
        supervised_(std::move(supervised)),
        B_(env.worlds()),
        D_(env.dofs()),
        O_(env.observation_dim()),
        H_(e.config.train.horizon),
        label_by_action_(e.config.train.expert_label == "action"),
        obs_(B_ * H_ * O_),
        act_(B_ * H_ * D_),
        logp_(B_ * H_),
        value_(B_ * H_),
        reward_(B_ * H_),
        last_(B_),
        expert_(B_ * H_ * D_),
        mask_(B_ * H_),
        clamped_(B_ * D_),
        scratch_(B_ * D_),
        gathered_obs_(B_ * O_),
        gathered_act_(B_ * D_),
        gathered_logp_(B_),
        gathered_value_(B_),
        done_(B_ * H_),
        dagger_(B_ * H_, 0) {
    if (e.config.train.dagger_labels > 0 || e.config.train.dagger_worlds > 0) {
      if (!e.physics->has(DT_PHYSICS_CAP_SAVE_RESTORE))
        throw ConfigError(e.config.where(e.config.train.dagger_labels > 0 ? "train.dagger_labels" : "train.dagger_worlds") +
                          ": the sampling planner needs the capability save_restore");
      planner_ = std::make_unique<SamplingPlanner>(e.config.track, env.control_step(), e.scene.substeps, D_,
                                                   env.fingertips());
      // Its own stream: the relabelled rows do not move the worlds' draws.
      std::seed_seq seq{static_cast<uint32_t>(e.config.learner.seed), static_cast<uint32_t>(start_iteration),
                        static_cast<uint32_t>(rank_of(run.group)), 0x5eedu};
      dagger_rng_.seed(seq);
    }
    // One stream per world of the group's worlds: the draws do not depend on how they are split.
    const std::size_t first = rank_of(run.group) * B_;
    // This rank's worlds among the group's first dagger_worlds: their plans, kept between steps.
    const std::size_t kept = std::min<std::size_t>(B_, e.config.train.dagger_worlds > first ? e.config.train.dagger_worlds - first : 0);
    if (planner_) kept_plans_.assign(kept, std::vector<double>(planner_->plan().size(), 0.0));
    for (std::size_t w = 0; w < B_; ++w) {
      const uint64_t seed = e.config.learner.seed;
      std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), static_cast<uint32_t>(start_iteration),
                        static_cast<uint32_t>(first + w)};
      rngs_.emplace_back(seq);
    }
    for (std::size_t w = 0; w < B_; ++w) reset_world(w);
  }

  Totals collect(Learner& learner) {
    Totals t;
    if (planner_) choose_relabelled_rows();
    // The worlds in two halves, the even and the odd ones: one half acts while the other steps
    // (TrackingEnv::start_step), so the learner's act hides behind physics. Each world still acts
    // on its own latest observation; the halves only take turns. With env.threads = 1 nothing
    // overlaps and the results are the same. Interleaved, not contiguous, halves keep a group's
    // act calls on the same worlds whatever the ranks (the learner draws a call's noise for the
    // group's rows in rank order). TrainRun::hide_act = false: every world acts, then every world
    // steps.
    const std::size_t stride = B_ > 1 && run_.hide_act ? 2 : 1, phases = H_ * stride;
    const auto finish = [&](std::size_t phase) {
      const auto t0 = Clock::now();
      env_.finish_steps();
      t.env_s += seconds_since(t0);
      after_step((phase / stride) * B_, phase % stride, stride, t);
    };
    for (std::size_t phase = 0; phase < phases; ++phase) {
      const std::size_t first = phase % stride;
      if (stride == 1 && phase > 0) finish(phase - 1);  // these worlds' last step first
      act((phase / stride) * B_, first, stride, learner, t);
      if (stride == 2 && phase > 0) finish(phase - 1);  // the other half's, stepped meanwhile
      const auto t0 = Clock::now();
      env_.start_step(clamped_.data(), first, stride);
      t.env_s += seconds_since(t0);
    }
    finish(phases - 1);
    const auto t0 = Clock::now();
    learner.act(env_.observations(), B_, false, scratch_.data(), nullptr, nullptr, last_.data());
    t.learner_s += seconds_since(t0);
    return t;
  }

  RolloutBatch batch() {
    RolloutBatch b;
    b.steps = H_;
    b.envs = B_;
    b.observations = obs_.data();
    b.actions = act_.data();
    b.log_probs = logp_.data();
    b.values = value_.data();
    b.rewards = reward_.data();
    b.dones = done_.data();
    b.last_values = last_.data();
    if (!supervised_.empty() || planner_) {
      b.expert_actions = expert_.data();
      b.expert_mask = mask_.data();
    }
    return b;
  }
  std::size_t rows() const { return B_ * H_; }

 private:
  // Worlds first, first + stride, ... of the step whose rows start at `row`: their
  // observations, the learner's sampled actions (gathered into one call), the expert labels and
  // the clamped actions they step with.
  void act(std::size_t row, std::size_t first, std::size_t stride, Learner& learner, Totals& t) {
    std::size_t n = 0;
    for (std::size_t w = first; w < B_; w += stride, ++n) {
      const double* o = env_.observations() + w * O_;
      std::copy(o, o + O_, obs_.begin() + static_cast<long>((row + w) * O_));
      std::copy(o, o + O_, gathered_obs_.begin() + static_cast<long>(n * O_));
    }
    auto t0 = Clock::now();
    learner.act(gathered_obs_.data(), n, false, gathered_act_.data(), nullptr, gathered_logp_.data(),
                gathered_value_.data());
    t.learner_s += seconds_since(t0);
    n = 0;
    for (std::size_t w = first; w < B_; w += stride, ++n) {
      std::copy(&gathered_act_[n * D_], &gathered_act_[(n + 1) * D_], &act_[(row + w) * D_]);
      logp_[row + w] = gathered_logp_[n];
      value_[row + w] = gathered_value_[n];
      label(row + w, w);
      for (std::size_t d = 0; d < D_; ++d) clamped_[w * D_ + d] = std::clamp(act_[(row + w) * D_ + d], -1.0, 1.0);
    }
    if (planner_) {
      t0 = Clock::now();  // the expert's planning is simulation: counted with the environment's time
      for (std::size_t w = first; w < B_; w += stride)
        if (dagger_[row + w] || w < kept_plans_.size()) relabel(row + w, w);
      t.env_s += seconds_since(t0);
    }
  }

  // After worlds first, first + stride, ... stepped: their rewards and ends; a world whose
  // episode ended starts another.
  void after_step(std::size_t row, std::size_t first, std::size_t stride, Totals& t) {
    for (std::size_t w = first; w < B_; w += stride) {
      reward_[row + w] = env_.rewards()[w];
      t.reward += env_.rewards()[w];
      done_[row + w] = env_.done(w) ? 1 : 0;
      if (!env_.done(w)) continue;
      ++t.episodes;
      t.episode_reward += env_.episode_reward(w);
      const SequenceMetrics m = env_.metrics(w);
      t.successes += !m.success.empty() && m.success[0];
      reset_world(w);
    }
  }

  // A demonstrated reference starts at frame 0, as its demonstration did: the labels are relative
  // to the cumulative residual, and a mid-reference start (residual 0, the demonstration's not)
  // would label a jump back onto the demonstration's accumulated targets, clamped at +-1.
  void reset_world(std::size_t w) {
    const std::vector<const Reference*>& refs = run_.references;
    std::mt19937_64& rng = rngs_[w];
    const Reference& r = *refs[std::uniform_int_distribution<std::size_t>(0, refs.size() - 1)(rng)];
    const bool random_start = e_.config.train.random_start && !supervised_.count(&r);
    const std::size_t frame =
        random_start ? std::uniform_int_distribution<std::size_t>(0, r.frames() - 2)(rng) : std::size_t{0};
    const double* baseline = nullptr;
    if (run_.baselines) {
      const auto it = run_.baselines->find(r.name);
      if (it != run_.baselines->end()) baseline = it->second.data();
    }
    env_.reset(w, r, frame, baseline);
    if (w < kept_plans_.size()) std::fill(kept_plans_[w].begin(), kept_plans_[w].end(), 0.0);  // a new episode
  }

  // Row `row` (world w's current step): the expert label and mask 1 on a demonstrated frame.
  void label(std::size_t row, std::size_t w) {
    double* out = &expert_[row * D_];
    mask_[row] = 0;
    std::fill(out, out + D_, 0.0);
    if (supervised_.empty()) return;
    const auto s = supervised_.find(env_.reference(w));
    const std::size_t f = env_.frame(w);
    if (s == supervised_.end() || f >= s->second->frames()) return;
    if (label_by_action_) {
      std::copy(&s->second->actions[f * D_], &s->second->actions[f * D_] + D_, out);
    } else {
      // The paper's label: the residual that reproduces the demonstration's targets from here.
      env_.action_rule().expert_action(env_.baseline(w) + (f + 1) * D_, &s->second->targets[f * D_],
                                       env_.cumulative_residual(w), out);
    }
    for (std::size_t d = 0; d < D_; ++d) out[d] = std::clamp(out[d], -1.0, 1.0);
    mask_[row] = 1;
  }

  // dagger_labels of this iteration's rows, drawn uniformly without replacement.
  void choose_relabelled_rows() {
    std::fill(dagger_.begin(), dagger_.end(), 0);
    const std::size_t rows = B_ * H_, wanted = std::min<std::size_t>(e_.config.train.dagger_labels, rows);
    for (std::size_t i = 0, chosen = 0; i < rows && chosen < wanted; ++i)  // selection sampling
      if (std::uniform_real_distribution<double>(0, 1)(dagger_rng_) * static_cast<double>(rows - i) <
          static_cast<double>(wanted - chosen)) {
        dagger_[i] = 1;
        ++chosen;
      }
  }

  // Row `row` (world w's current step): the sampling planner's first action from this very state
  // as the label (DAgger: the expert labels the states the policy visits); a fresh plan, or for
  // the first dagger_worlds worlds the one kept from the world's previous step.
  void relabel(std::size_t row, std::size_t w) {
    const Reference& r = *env_.reference(w);
    const std::size_t f = env_.frame(w);
    if (f + 1 >= r.frames()) return;
    const bool kept = w < kept_plans_.size();
    env_.save_world(w, saved_);
    if (kept)
      planner_->set_plan(kept_plans_[w]);
    else
      planner_->clear();
    planner_->refine(env_.model(w), saved_, env_.cumulative_residual(w), r, env_.baseline(w), f, dagger_rng_);
    // The plan is a weighted mean of clamped actions: already within [-1, 1].
    std::copy(planner_->first_action(), planner_->first_action() + D_, &expert_[row * D_]);
    mask_[row] = e_.config.train.dagger_weight;
    if (kept) {  // the world steps on: its plan does too
      planner_->shift();
      kept_plans_[w] = planner_->plan();
    }
  }

  const Experiment& e_;
  const TrainRun& run_;
  TrackingEnv& env_;
  const std::map<const Reference*, const Demonstration*> supervised_;
  const std::size_t B_, D_, O_, H_;
  std::vector<std::mt19937_64> rngs_;  // by world
  const bool label_by_action_;
  std::vector<double> obs_, act_, logp_, value_, reward_, last_, expert_, mask_, clamped_, scratch_;
  std::vector<double> gathered_obs_, gathered_act_, gathered_logp_, gathered_value_;  // one act call's worlds
  std::vector<uint8_t> done_;
  std::vector<uint8_t> dagger_;  // rows relabelled this iteration
  std::unique_ptr<SamplingPlanner> planner_;  // train.dagger_labels or dagger_worlds > 0
  std::vector<std::vector<double>> kept_plans_;  // this rank's dagger_worlds worlds' plans
  std::mt19937_64 dagger_rng_;
  std::vector<double> saved_;
};

// The group's rollout: every rank's totals summed (one rank: as collected).
RolloutCollector::Totals group_totals(RolloutCollector::Totals t, const Collective* group) {
  if (ranks_of(group) <= 1) return t;
  double sums[4] = {t.reward, t.episode_reward, static_cast<double>(t.episodes), static_cast<double>(t.successes)};
  sum_over(group, sums, 4);
  t.reward = sums[0];
  t.episode_reward = sums[1];
  t.episodes = static_cast<int>(sums[2]);
  t.successes = static_cast<int>(sums[3]);
  return t;
}

// What one iteration measured: a row of train.csv (kCsvHeader's columns) and the progress note.
struct IterationRecord {
  unsigned iteration = 0;
  long transitions = 0;
  std::size_t rows = 0;  // transitions in this iteration, over the group
  double wall_s = 0, env_s = 0, learner_s = 0;  // this iteration's wall time; the run's totals so far
  RolloutCollector::Totals rollout;
  dt_learner_stats stats{};
  Validation validation{std::nan(""), std::nan(""), std::nan("")};  // NaN: not validated this iteration
};

std::string csv_row(const IterationRecord& r, const std::string& provenance_cells) {
  const RolloutCollector::Totals& t = r.rollout;
  const double rows = static_cast<double>(r.rows);
  std::ostringstream row;
  row << std::setprecision(6) << r.iteration << ',' << r.transitions << ',' << r.wall_s << ',' << rows / r.wall_s << ','
      << r.env_s << ',' << r.learner_s << ',' << t.reward / rows << ',' << t.episodes << ','
      << (t.episodes ? t.episode_reward / t.episodes : std::nan("")) << ','
      << (t.episodes ? 100.0 * t.successes / t.episodes : std::nan("")) << ',' << r.stats.policy_loss << ','
      << r.stats.value_loss << ',' << r.stats.imitation_loss << ',' << r.stats.kl << ',' << r.stats.learning_rate << ','
      << r.stats.sigma << ',' << r.validation.success << ',' << 100.0 * r.validation.translation << ','
      << r.validation.reward << ',' << std::setprecision(15) << unix_now() << ',' << provenance_cells;
  return row.str();
}

std::string progress_note(const IterationRecord& r, double best_success) {
  const RolloutCollector::Totals& t = r.rollout;
  std::ostringstream note;
  note << std::fixed << std::setprecision(0) << static_cast<double>(r.rows) / r.wall_s << " trans/s  r/step "
       << std::setprecision(3) << t.reward / static_cast<double>(r.rows);
  if (t.episodes) note << "  succ " << std::setprecision(0) << 100.0 * t.successes / t.episodes << "%";
  if (best_success >= 0) note << "  best val " << std::setprecision(0) << best_success << "%";
  return note.str();
}

}  // namespace

TrainResult train_policy(const Experiment& e, const ReferenceSet& refs, const TrainRun& run) {
  const TrainConfig& c = e.config.train;
  if (run.references.empty()) throw Error("train: no references to train on");
  const Collective* group = run.group;
  const bool lead = rank_of(group) == 0;  // writes the run directory
  std::filesystem::create_directories(run.run_dir);
  const std::string last_path = run.run_dir + "/last.ckpt", best_path = run.run_dir + "/best.ckpt",
                    csv_path = run.run_dir + "/train.csv", events_path = run.run_dir + "/events.out.tfevents.dextrack";
  const std::string provenance_cells = std::to_string(e.config.learner.seed) + "," + build_version() + "," +
                                       build_commit() + "," + plugin_versions(e);
  TrackingEnv env(e, refs, worlds_per_rank(e.config.env, e.config.source, group));
  const std::size_t D = env.dofs(), O = env.observation_dim();
  const unsigned iterations = run.iterations ? run.iterations : c.iterations;

  // The learner, fresh or resumed with the loop's counters.
  std::unique_ptr<Learner> learner;
  TrainResult result;
  unsigned start = 0;
  std::vector<std::string> csv_rows;
  if (run.resume && std::filesystem::exists(last_path)) {
    learner = load_policy(e, last_path, O, D, group);
    const nlohmann::json meta = read_checkpoint(last_path);
    start = meta.at("iteration").get<unsigned>();
    result.resumed_at = start;
    result.transitions = meta.at("transitions").get<long>();
    result.best_success = meta.at("best_success").get<double>();
    result.best_translation_error = meta.at("best_T_err_m").get<double>();
    // Absent from checkpoints written before train.select_by: any validation beats it.
    const nlohmann::json reward = meta.value("best_reward", nlohmann::json());
    if (reward.is_number()) result.best_reward = reward.get<double>();
    csv_rows = read_csv_rows(csv_path, start);
    if (lead) log::write(log::Level::info, "train", "resuming " + run.run_dir + " at iteration " + std::to_string(start));
  } else {
    learner = make_learner(e, O, D, group);
  }
  auto meta_now = [&](unsigned iteration) {
    nlohmann::json m = checkpoint_metadata(*learner, e.config.learner.seed);
    m["iteration"] = iteration;
    m["transitions"] = result.transitions;
    m["best_success"] = result.best_success;
    m["best_T_err_m"] = result.best_translation_error;
    if (std::isfinite(result.best_reward)) m["best_reward"] = result.best_reward;
    m["references"] = e.config.references.path;
    m["mode"] = c.mode;
    return m;
  };

  auto supervised = supervised_references(c, run, D);
  result.supervised_references = supervised.size();
  RolloutCollector rollouts(e, run, env, std::move(supervised), start);
  const std::size_t rows = rollouts.rows() * ranks_of(group);  // the group's

  // The untrained policy (a zero residual: replay) is the first candidate for best.ckpt, so
  // training can only improve on it in validation.
  if (start == 0 && !run.validation.empty()) {
    const Validation v = validate(e, refs, run.validation, *learner, run.baselines, group);
    keep_best(v, result);
    result.start_validation_reward = v.reward;
    if (lead) write_checkpoint(best_path, *learner, meta_now(0));
  }
  Progress progress(run.label, iterations, "it", start);
  const TrackingEnv::Timing before_loop = env.timing();
  const auto started = Clock::now();
  double env_s = 0, learner_s = 0, act_s = 0;
  for (unsigned it = start; it < iterations; ++it) {
    const auto it_start = Clock::now();
    IterationRecord record;
    record.rollout = group_totals(rollouts.collect(*learner), group);
    const auto t0 = Clock::now();
    record.stats = learner->update(rollouts.batch());
    env_s += record.rollout.env_s;
    act_s += record.rollout.learner_s;
    learner_s += record.rollout.learner_s + seconds_since(t0);
    result.transitions += static_cast<long>(rows);

    const unsigned done_iterations = it + 1;
    const bool final_iteration = done_iterations == iterations;
    if (!run.validation.empty() && (done_iterations % c.eval_every == 0 || final_iteration)) {
      const Validation v = validate(e, refs, run.validation, *learner, run.baselines, group);
      record.validation = v;
      result.validation_reward = v.reward;
      if (better_validation(c.select_by, v.success, v.translation, v.reward, result)) {
        keep_best(v, result);
        if (lead) write_checkpoint(best_path, *learner, meta_now(done_iterations));
      }
    }
    record.iteration = done_iterations;
    record.transitions = result.transitions;
    record.rows = rows;
    record.wall_s = seconds_since(it_start);
    record.env_s = env_s;
    record.learner_s = learner_s;
    csv_rows.push_back(csv_row(record, provenance_cells));
    if (lead && (done_iterations % c.checkpoint_every == 0 || final_iteration)) {
      // The log first: a run killed between the two resumes from the older checkpoint and drops the
      // log's rows past it, while a checkpoint newer than the log would leave a gap in it.
      write_file_atomic(csv_path, csv_text(csv_rows));
      write_file_atomic(events_path, tensorboard_events(csv_rows));
      write_checkpoint(last_path, *learner, meta_now(done_iterations));
    }
    if (lead && run.show_progress) {
      progress.note(progress_note(record, result.best_success));
      progress.update(done_iterations);
    }
    result.iterations = done_iterations;
  }
  if (lead && run.show_progress) progress.finish();
  barrier_of(group);  // the others may read what rank 0 wrote
  result.wall_s = seconds_since(started);
  result.env_s = env_s;
  result.learner_s = learner_s;
  result.act_s = act_s;
  const TrackingEnv::Timing timing = env.timing();
  result.physics_cpu_s = timing.physics_s;
  result.env_cpu_s = timing.step_s;
  result.reset_s = timing.reset_s - before_loop.reset_s;
  result.worlds_created = timing.worlds_created - before_loop.worlds_created;
  result.best_checkpoint = best_path;
  result.last_checkpoint = last_path;
  return result;
}

}  // namespace dt
