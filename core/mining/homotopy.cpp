#include "core/mining/homotopy.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <numeric>

#include "core/adapters/generator.hpp"
#include "core/common/error.hpp"
#include "core/common/progress.hpp"
#include "core/data/object_features.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/trackers/sampling_tracker.hpp"

namespace dt {

namespace {

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(s);
}


std::vector<double> gyration_radii(const ObjectModel& object) {
  double mass = 0;
  Eigen::Vector3d com;
  Eigen::Matrix3d inertia;
  object.mass_properties(mass, com, inertia);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia);
  std::vector<double> r;
  for (int k = 0; k < 3; ++k) r.push_back(std::sqrt(std::max(0.0, solver.eigenvalues()[k]) / std::max(mass, 1e-12)));
  std::sort(r.begin(), r.end());
  return r;
}

}  // namespace

std::vector<TaskFeature> task_features(const Experiment& e, const ReferenceSet& refs,
                                       const std::vector<const Reference*>& tasks) {
  std::map<std::string, std::vector<double>> latent;
  if (e.config.env.object_features) latent = read_object_features(features_path(e.config.features, e.config.references)).by_object;
  std::vector<TaskFeature> out;
  for (const Reference* r : tasks) {
    TaskFeature f;
    const auto it = latent.find(r->object_id);
    f.geometry = it != latent.end() ? it->second : gyration_radii(refs.object(r->object_id));
    const std::size_t T = r->frames();
    const Eigen::Vector3d object0 = r->object_pose(0).position;
    for (std::size_t k = 0; k < kTrajectorySamples; ++k) {
      const std::size_t t = k * (T - 1) / (kTrajectorySamples - 1);
      const Eigen::Vector3d o = r->object_pose(t).position - object0;
      for (int a = 0; a < 3; ++a) f.trajectory.push_back(o[a]);
      for (int a = 0; a < 3; ++a) f.trajectory.push_back(r->qpos(t)[a] - r->qpos(0)[a]);
    }
    out.push_back(std::move(f));
  }
  return out;
}

TaskDistance::TaskDistance(std::vector<TaskFeature> features) : features_(std::move(features)) {
  std::vector<double> g, t;
  for (std::size_t i = 0; i < features_.size(); ++i)
    for (std::size_t j = i + 1; j < features_.size(); ++j) {
      g.push_back(distance(features_[i].geometry, features_[j].geometry));
      t.push_back(distance(features_[i].trajectory, features_[j].trajectory));
    }
  geometry_scale_ = std::max(g.empty() ? 1.0 : upper_median(g), 1e-12);
  trajectory_scale_ = std::max(median(t), 1e-12);
}

double TaskDistance::operator()(std::size_t i, std::size_t j) const {
  return distance(features_.at(i).geometry, features_.at(j).geometry) / geometry_scale_ +
         distance(features_.at(i).trajectory, features_.at(j).trajectory) / trajectory_scale_;
}

std::vector<std::size_t> TaskDistance::neighbours(std::size_t i, std::size_t k) const {
  std::vector<std::size_t> others;
  for (std::size_t j = 0; j < features_.size(); ++j)
    if (j != i) others.push_back(j);
  std::stable_sort(others.begin(), others.end(), [&](std::size_t a, std::size_t b) { return (*this)(i, a) < (*this)(i, b); });
  if (others.size() > k) others.resize(k);
  return others;
}

std::vector<double> transfer_result(const Demonstration& result, const Reference& parent, const Reference& child) {
  const std::size_t D = child.dofs, Tc = child.frames(), Tp = parent.frames();
  if (parent.dofs != D || result.dofs != D) throw Error("homotopy transfer: '" + parent.name + "' and '" + child.name + "' differ in DoF");
  if (result.frames() + 1 != Tp)
    throw Error("homotopy transfer: the result of '" + parent.name + "' has " + std::to_string(result.frames()) +
                " frames, its reference " + std::to_string(Tp));
  // The parent's residual per frame (frame 0: none).
  const auto residual = [&](std::size_t t, std::size_t d) {
    return t == 0 ? 0.0 : result.targets[(t - 1) * D + d] - parent.qpos(t)[d];
  };
  std::vector<double> baseline(Tc * D);
  for (std::size_t t = 0; t < Tc; ++t) {
    const double s = Tc > 1 ? static_cast<double>(t) * static_cast<double>(Tp - 1) / static_cast<double>(Tc - 1) : 0.0;
    const std::size_t a = std::min(static_cast<std::size_t>(s), Tp - 1), b = std::min(a + 1, Tp - 1);
    const double w = s - static_cast<double>(a);
    for (std::size_t d = 0; d < D; ++d)
      baseline[t * D + d] = child.qpos(t)[d] + (1 - w) * residual(a, d) + w * residual(b, d);
  }
  return baseline;
}

std::vector<std::size_t> backtrace(const std::vector<long>& parent, std::size_t task) {
  std::vector<std::size_t> path{task};
  std::vector<bool> seen(parent.size(), false);
  seen.at(task) = true;
  for (long p = parent.at(task); p >= 0; p = parent.at(static_cast<std::size_t>(p))) {
    if (seen.at(static_cast<std::size_t>(p))) break;  // a cycle: stop before repeating
    seen[static_cast<std::size_t>(p)] = true;
    path.push_back(static_cast<std::size_t>(p));
  }
  return path;
}


JobRunner::JobRunner(const Experiment& e, const Collective* group, std::string dir)
    : e_(e), group_(group), dir_(std::move(dir)), shared_(ranks_of(group) > 1) {
  if (shared_ && dir_.empty()) throw Error("tracking jobs across ranks need a directory to exchange results in");
}

std::vector<Demonstration> JobRunner::run(const std::string& round, std::size_t count,
                                          const std::function<Demonstration(std::size_t)>& job, Progress* progress) const {
  std::vector<Demonstration> out(count);
  if (!shared_) {
    for (std::size_t i = 0; i < count; ++i) {
      out[i] = job(i);
      if (progress) progress->update(static_cast<long>(i + 1));
    }
    return out;
  }
  const std::string hand = e_.hand.plugin_name;
  const std::vector<std::string> dofs = dof_names(e_.hand);
  const auto file = [&](std::size_t i) { return dir_ + "/" + round + "/job" + std::to_string(i) + ".h5"; };
  std::filesystem::create_directories(dir_ + "/" + round);
  long done = 0;
  for (std::size_t i = rank_of(group_); i < count; i += ranks_of(group_)) {
    if (!std::filesystem::exists(file(i))) write_demonstrations(file(i), hand, dofs, {job(i)});
    if (progress) progress->update(++done);
  }
  barrier_of(group_);
  for (std::size_t i = 0; i < count; ++i) {
    DemonstrationSet set = read_demonstrations(file(i));
    if (set.by_reference.size() != 1) throw InputError(file(i) + ": expected one demonstration");
    out[i] = std::move(set.by_reference.begin()->second);
  }
  return out;
}

HomotopyResult homotopy_search(const Experiment& e, const ReferenceSet& refs, const std::vector<const Reference*>& tasks,
                               bool show_progress, const std::vector<Demonstration>* base, const Collective* group,
                               const std::string& exchange_dir) {
  const HomotopyConfig& c = e.config.homotopy;
  const std::size_t N = tasks.size();
  HomotopyResult r;
  r.tasks = tasks;
  r.parent.assign(N, -1);
  r.solved_at.assign(N, static_cast<unsigned>(-1));
  const TaskDistance distance(task_features(e, refs, tasks));
  const JobRunner runner(e, group, exchange_dir);
  show_progress = show_progress && rank_of(group) == 0;
  if (base) {
    r.plain = *base;
  } else {
    Progress plain_progress("homotopy: plain", static_cast<long>(N), "tasks");
    r.plain = runner.run("plain", N, [&](std::size_t i) { return track_sampling(e, refs, *tasks[i]).demonstration; },
                         show_progress ? &plain_progress : nullptr);
    if (show_progress) plain_progress.finish();
  }
  for (std::size_t i = 0; i < N; ++i)
    if (r.plain[i].success) r.solved_at[i] = 0;
  r.best = r.plain;
  std::vector<unsigned> version(N, 0);                     // bumps when a task's best changes
  std::map<std::pair<std::size_t, std::size_t>, unsigned> tried;  // (child, parent) -> parent version
  std::mt19937_64 rng(c.seed);
  const std::size_t M = std::min<std::size_t>(c.neighbours, N > 0 ? N - 1 : 0);
  for (unsigned k = 1; k <= c.iterations; ++k) {
    const std::vector<Demonstration> snapshot = r.best;  // every child sees the previous round's results
    const std::vector<unsigned> versions = version;
    struct Job {
      std::size_t child, parent;
      bool random;
    };
    std::vector<Job> jobs;
    for (std::size_t i = 0; i < N; ++i) {
      if (r.best[i].success) continue;
      for (std::size_t j : distance.neighbours(i, M)) {
        const auto key = std::make_pair(i, j);
        const auto it = tried.find(key);
        if (it != tried.end() && it->second == versions[j]) continue;
        tried[key] = versions[j];
        jobs.push_back({i, j, false});
      }
      if (k == 1 && c.random_parents) {
        std::vector<double> weights(N, 1.0);
        weights[i] = 0;
        for (std::size_t j : weighted_sample(weights, M, rng)) jobs.push_back({i, j, true});
      }
    }
    if (jobs.empty()) break;
    Progress progress("homotopy: round " + std::to_string(k), static_cast<long>(jobs.size()), "transfers");
    const std::vector<Demonstration> results = runner.run(
        "round" + std::to_string(k), jobs.size(),
        [&](std::size_t i) {
          const Job& job = jobs[i];
          const std::vector<double> baseline = transfer_result(snapshot[job.parent], *tasks[job.parent], *tasks[job.child]);
          return track_sampling(e, refs, *tasks[job.child], baseline.data()).demonstration;
        },
        show_progress ? &progress : nullptr);
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      const Job& job = jobs[i];
      const Demonstration& d = results[i];
      HomotopyAttempt a{job.child, job.parent, k, job.random, d.episode_reward, d.success, better_demonstration(d, r.plain[job.child])};
      r.attempts.push_back(a);
      if (!job.random && better_demonstration(d, r.best[job.child])) {
        r.best[job.child] = d;
        r.best[job.child].tracker = "sampling+homotopy";
        r.parent[job.child] = static_cast<long>(job.parent);
        ++version[job.child];
        if (d.success && r.solved_at[job.child] == static_cast<unsigned>(-1)) r.solved_at[job.child] = k;
      }
    }
    if (show_progress) progress.finish();
  }
  return r;
}



std::vector<double> task_representations(const std::vector<TaskFeature>& features, std::size_t components,
                                         std::size_t* dim) {
  const std::size_t N = features.size();
  std::vector<Eigen::MatrixXd> blocks;
  for (int which = 0; which < 2; ++which) {
    const std::size_t width = which == 0 ? features.at(0).geometry.size() : features.at(0).trajectory.size();
    Eigen::MatrixXd m(static_cast<long>(N), static_cast<long>(width));
    for (std::size_t i = 0; i < N; ++i) {
      const std::vector<double>& v = which == 0 ? features[i].geometry : features[i].trajectory;
      for (std::size_t k = 0; k < width; ++k) m(static_cast<long>(i), static_cast<long>(k)) = v.at(k);
    }
    m.rowwise() -= m.colwise().mean();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const long keep = std::min<long>(static_cast<long>(components), svd.matrixV().cols());
    blocks.push_back(m * svd.matrixV().leftCols(keep));
  }
  const long D = blocks[0].cols() + blocks[1].cols();
  Eigen::MatrixXd r(static_cast<long>(N), D);
  r << blocks[0], blocks[1];
  for (long k = 0; k < D; ++k) {
    const double sd = std::sqrt(r.col(k).squaredNorm() / std::max<double>(1.0, static_cast<double>(N)));
    if (sd > 1e-12) r.col(k) /= sd;
  }
  *dim = static_cast<std::size_t>(D);
  std::vector<double> out(N * static_cast<std::size_t>(D));
  for (std::size_t i = 0; i < N; ++i)
    for (long k = 0; k < D; ++k) out[i * static_cast<std::size_t>(D) + static_cast<std::size_t>(k)] = r(static_cast<long>(i), k);
  return out;
}

std::size_t nearest_task(const std::vector<double>& reps, std::size_t dim, const double* x, const std::vector<bool>& excluded) {
  const std::size_t N = reps.size() / dim;
  std::size_t best = N;
  double best_d = 1e300;
  for (std::size_t j = 0; j < N; ++j) {
    if (excluded[j]) continue;
    double d = 0;
    for (std::size_t k = 0; k < dim; ++k) d += (x[k] - reps[j * dim + k]) * (x[k] - reps[j * dim + k]);
    if (d < best_d) best_d = d, best = j;
  }
  return best;
}

std::unique_ptr<Generator> train_homotopy_generator(const Experiment& e, const std::shared_ptr<const Plugin>& plugin,
                                                    unsigned seed, const std::vector<double>& reps, std::size_t dim,
                                                    const std::vector<double>& parents,
                                                    const std::vector<double>& children, double* losses) {
  const HomotopyConfig& c = e.config.homotopy;
  auto g = std::make_unique<Generator>(plugin, dim, dim, seed, c.generator_options);
  const double unconditional = g->train(reps, {}, c.generator_steps);
  const double conditional = parents.empty() ? 0.0 : g->train(parents, children, c.generator_steps);
  if (losses) losses[0] = unconditional, losses[1] = conditional;
  return g;
}

std::vector<std::size_t> propose_parents(Generator& g, const std::vector<double>& reps, std::size_t dim,
                                         const std::vector<double>& condition, std::size_t count,
                                         std::vector<bool> excluded) {
  std::vector<double> conditions;
  for (std::size_t k = 0; k < 4 * count; ++k) conditions.insert(conditions.end(), condition.begin(), condition.end());
  const std::vector<double> proposals = g.sample(conditions, 4 * count);
  std::vector<std::size_t> chosen;
  for (std::size_t k = 0; k < 4 * count && chosen.size() < count; ++k) {
    const std::size_t j = nearest_task(reps, dim, &proposals[k * dim], excluded);
    if (j >= excluded.size()) break;
    excluded[j] = true;  // distinct parents
    chosen.push_back(j);
  }
  return chosen;
}

GeneratorReport evaluate_generator(const Experiment& e, const ReferenceSet& refs, const HomotopyResult& search,
                                   const std::shared_ptr<const Plugin>& plugin, bool show_progress) {
  const HomotopyConfig& c = e.config.homotopy;
  const std::vector<const Reference*>& tasks = search.tasks;
  const std::size_t N = tasks.size(), M = std::min<std::size_t>(c.neighbours, N > 0 ? N - 1 : 0);
  std::size_t R = 0;
  const std::vector<double> rep = task_representations(task_features(e, refs, tasks), 8, &R);
  const auto row = [&](std::size_t i) { return std::vector<double>(rep.begin() + static_cast<long>(i * R), rep.begin() + static_cast<long>((i + 1) * R)); };
  // Round-1 results are transfers of plain results: reuse them for the same (child, parent).
  std::map<std::pair<std::size_t, std::size_t>, HomotopyAttempt> first_round;
  for (const HomotopyAttempt& a : search.attempts)
    if (a.iteration == 1) first_round[{a.child, a.parent}] = a;
  GeneratorReport report;
  std::vector<std::unique_ptr<Generator>> models;
  for (int fold = 0; fold < 2; ++fold) {
    std::vector<double> parents, children;
    for (const HomotopyAttempt& a : search.attempts) {
      if (a.random || !a.effective || static_cast<int>(a.child % 2) == fold) continue;  // hold this fold's children out
      const auto p = row(a.parent), ch = row(a.child);
      parents.insert(parents.end(), p.begin(), p.end());
      children.insert(children.end(), ch.begin(), ch.end());
      ++report.pairs;
    }
    double losses[2];
    models.push_back(train_homotopy_generator(e, plugin, c.seed + static_cast<unsigned>(fold), rep, R, parents, children, losses));
    report.loss_unconditional = losses[0];
    if (!parents.empty()) report.loss_conditional = losses[1];
  }
  std::vector<std::size_t> unsolved;
  for (std::size_t i = 0; i < N; ++i)
    if (!search.plain[i].success) unsolved.push_back(i);
  Progress progress("homotopy: generator", static_cast<long>(unsolved.size()), "tasks");
  long done = 0;
  for (std::size_t i : unsolved) {
    Generator& g = *models[i % 2];
    std::vector<bool> self(N, false);
    self[i] = true;
    for (std::size_t j : propose_parents(g, rep, R, row(i), M, self)) {
      const auto cached = first_round.find({i, j});
      if (cached != first_round.end()) {
        HomotopyAttempt a = cached->second;
        a.random = false;
        report.attempts.push_back(a);
        continue;
      }
      const std::vector<double> baseline = transfer_result(search.plain[j], *tasks[j], *tasks[i]);
      const Demonstration d = track_sampling(e, refs, *tasks[i], baseline.data()).demonstration;
      report.attempts.push_back({i, j, 1, false, d.episode_reward, d.success, better_demonstration(d, search.plain[i])});
    }
    // A path by recursive queries, no search.
    std::vector<std::size_t> path{i};
    std::vector<bool> visited(N, false);
    visited[i] = true;
    for (unsigned k = 0; k < c.iterations && !search.plain[path.back()].success; ++k) {
      const std::vector<double> one = g.sample(row(path.back()), 1);
      const std::size_t j = nearest_task(rep, R, one.data(), visited);
      if (j >= N) break;
      visited[j] = true;
      path.push_back(j);
    }
    report.paths.push_back(path);
    if (show_progress) progress.update(++done);
  }
  if (show_progress) progress.finish();
  return report;
}

}  // namespace dt
