#include "deploy_cli.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/adapters/robot.hpp"
#include "core/common/run_outputs.hpp"
#include "core/common/error.hpp"
#include "core/common/progress.hpp"
#include "core/config/config.hpp"
#include "core/deploy/deploy.hpp"
#include "core/report/report.hpp"
#include "core/report/viewer.hpp"
#include "core/stages/run_dir.hpp"

namespace dt::cli {
namespace fs = std::filesystem;

namespace {

std::string number(double v, int precision) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

void print_sequences(const DeployResult& d, const EvalResult* eval, std::ostream& out) {
  out << std::left << std::setw(30) << "sequence" << std::right << std::setw(7) << "cycles" << std::setw(6) << "held"
      << std::setw(9) << "cycle ms" << std::setw(8) << "max ms" << std::setw(6) << "late" << std::setw(11)
      << "T_err(cm)" << std::setw(9) << "replayed" << std::setw(8) << "eval" << std::setw(7) << "succ" << std::setw(6)
      << "eval" << "  stopped\n";
  for (std::size_t i = 0; i < d.sequences.size(); ++i) {
    const DeployedSequence& s = d.sequences[i];
    const SequenceMetrics* ev = nullptr;
    if (eval)
      for (const SequenceMetrics& m : eval->sequences)
        if (m.name == s.metrics.name) ev = &m;
    out << std::left << std::setw(30) << s.metrics.name.substr(0, 29) << std::right << std::setw(7) << s.cycles
        << std::setw(6) << s.held_cycles << std::setw(9) << number(s.mean_cycle_ms, 2) << std::setw(8)
        << number(s.max_cycle_ms, 2) << std::setw(6) << s.overruns << std::setw(11)
        << number(100 * s.metrics.translation_error, 2) << std::setw(9) << number(100 * s.replayed.translation_error, 2)
        << std::setw(8) << (ev ? number(100 * ev->translation_error, 2) : "-") << std::setw(7)
        << (s.metrics.success.empty() ? "-" : s.metrics.success[0] ? "yes" : "no") << std::setw(6)
        << (ev && !ev->success.empty() ? (ev->success[0] ? "yes" : "no") : "-") << "  "
        << (!s.stopped.empty() ? s.stopped
            : s.metrics.outcome != Outcome::completed ? std::string("the object ") + outcome_name(s.metrics.outcome)
                                                       : std::string("-"))
        << "\n";
  }
}

nlohmann::json sequence_json(const DeployedSequence& s) {
  return {{"name", s.metrics.name},
          {"split", s.metrics.split},
          {"cycles", s.cycles},
          {"held_cycles", s.held_cycles},
          {"late_cycles", s.overruns},
          {"mean_cycle_ms", s.mean_cycle_ms},
          {"max_cycle_ms", s.max_cycle_ms},
          {"max_finger_step_rad", s.max_finger_step},
          {"max_command_beyond_limits", s.max_command_excess},
          {"T_err_cm", 100 * s.metrics.translation_error},
          {"R_err_rad", s.metrics.rotation_error},
          {"replayed_T_err_cm", 100 * s.replayed.translation_error},
          {"replayed_R_err_rad", s.replayed.rotation_error},
          {"success", s.metrics.success},
          {"replayed_success", s.replayed.success},
          {"stopped", s.stopped},
          {"outcome", outcome_name(s.metrics.outcome)},
          {"fault_cycle", s.fault_cycle},
          {"log", s.csv}};
}

void print_split_pair(const std::string& label, const std::vector<SequenceMetrics>& seqs, std::ostream& out) {
  const SplitMetrics s = summarise_every("all", seqs);
  out << std::left << std::setw(34) << label << std::right << std::setw(6) << s.sequences << std::setw(11)
      << number(100 * s.translation_error, 2) << std::setw(8) << number(s.rotation_error, 3) << std::setw(9)
      << number(s.wrist_error, 4) << std::setw(9) << number(s.finger_error, 4) << std::setw(8)
      << number(s.success_rate[0], 1) << std::setw(8) << number(s.success_rate[1], 1) << "\n";
}

std::string indent(const std::string& lines) {
  if (lines.empty()) return "";
  std::string out = "  ";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    out += lines[i];
    if (lines[i] == '\n' && i + 1 < lines.size()) out += "  ";
  }
  return out;
}

}  // namespace

int probe_command(const Experiment& e, const PluginHost& host, bool dry_run) {
  const DeployConfig& c = e.config.deploy;
  Robot robot(host.get(c.robot.plugin, DT_KIND_ROBOT), e.hand, c.robot.options, dry_run);
  std::cout << "probe " << c.robot.plugin << (dry_run ? " (its stand-in: a simulated bus)" : "")
            << ": nothing is written to the motors, nothing moves\n";
  try {
    robot.probe();
  } catch (const std::exception& error) {
    std::cout << indent(robot.report()) << std::flush;
    throw;
  }
  std::cout << indent(robot.report()) << "probe: all " << robot.joint_count() << " joints answer\n";
  return 0;
}

int hold_command(const Experiment& e, const PluginHost& host, bool dry_run, double seconds) {
  const DeployConfig& c = e.config.deploy;
  Robot robot(host.get(c.robot.plugin, DT_KIND_ROBOT), e.hand, c.robot.options, dry_run);
  std::cout << "hold " << c.robot.plugin << (dry_run ? " (its stand-in: a simulated bus)" : "") << " where it is for "
            << number(seconds, 1) << " s at " << c.rate_hz << " Hz\n";
  robot.configure();
  std::cout << indent(robot.report());
  const std::size_t n = robot.size();
  std::vector<double> start(n), now(n), drift(n, 0.0);
  if (!robot.read(start.data())) throw PluginError(DT_ERROR_GENERIC, robot.name() + ": first read failed: " + robot.fault());
  robot.activate();
  std::cout << indent(robot.report());
  const auto begin = std::chrono::steady_clock::now();
  const auto cycle = std::chrono::duration<double>(1.0 / c.rate_hz);
  std::size_t cycles = 0;
  bool failed = false;
  for (; std::chrono::steady_clock::now() - begin < std::chrono::duration<double>(seconds); ++cycles) {
    if (!robot.read(now.data())) {
      failed = true;
      break;
    }
    for (std::size_t j = 0; j < n; ++j) drift[j] = std::max(drift[j], std::abs(now[j] - start[j]));
    std::this_thread::sleep_until(begin + (cycles + 1) * cycle);
  }
  std::cout << "joint  start_rad  max_drift_rad\n";
  for (std::size_t j = 0; j < n; ++j)
    std::cout << std::setw(5) << j << std::setw(11) << number(start[j], 3) << std::setw(15) << number(drift[j], 4) << "\n";
  if (failed) {
    std::cout << "hold stopped after " << cycles << " cycles: " << robot.fault() << "\n";
    return 3;
  }
  robot.deactivate();  // torque stays on: the hand keeps holding
  std::cout << "held " << cycles << " cycles; the hand still holds (torque on)\n";
  return 0;
}

int deploy_command(const Experiment& e, Controller& controller, const PluginHost& host, bool dry_run) {
  const ReferenceSet refs = load_experiment_references(e);
  const std::vector<const Reference*> sequences = select_deploy_sequences(refs, e.config.deploy, e.config.eval, e.config.source);
  const fs::path run_dir = e.config.run_dir + "_deploy";
  fs::create_directories(run_dir);
  const DeployConfig& c = e.config.deploy;
  DeployOptions options;
  options.dry_run = dry_run;
  std::cout << "deploy " << controller.name() << " on " << sequences.size() << " sequences at " << c.rate_hz
            << " Hz: robot " << c.robot.plugin << (c.arm.plugin.empty() ? "" : ", arm " + c.arm.plugin)
            << ", wrist " << c.wrist << ", perception " << c.perception.plugin << ", target " << c.target
            << (dry_run ? " (dry run: simulated Dynamixel bus, simulated arm and perception)" : "") << std::endl;
  const DeployResult d = deploy(e, refs, sequences, controller, host, run_dir.string(), options);

  std::ostringstream table;
  if (!d.bring_up.empty()) table << "bring-up\n" << indent(d.bring_up) << "\n";
  EvalResult eval;
  if (dry_run) {
    // The same controller, the same sequences, the ordinary evaluation: what the dry run should match.
    eval = evaluate(e, refs, sequences, controller, false, false);
  }
  print_sequences(d, dry_run ? &eval : nullptr, table);
  std::vector<SequenceMetrics> replayed;
  for (const DeployedSequence& s : d.sequences) replayed.push_back(s.replayed);
  table << "\n" << std::left << std::setw(34) << "medians, all sequences" << std::right << std::setw(6) << "seqs"
        << std::setw(11) << "T_err(cm)" << std::setw(8) << "R_err" << std::setw(9) << "E_wrist" << std::setw(9)
        << "E_finger" << std::setw(8) << "succ20" << std::setw(8) << "succ40" << "\n";
  print_split_pair(dry_run ? "deploy (dry run, simulated world)" : "deploy (perceived object)", d.eval.sequences, table);
  if (dry_run) {
    print_split_pair("deploy log replayed in simulation", replayed, table);
    print_split_pair("eval (same controller, sequences)", eval.sequences, table);
  }
  if (!d.robot_fault.empty()) table << "robot safe state: " << d.robot_fault << "\n";

  nlohmann::json json;
  json["controller"] = controller.name();
  json["dry_run"] = dry_run;
  json["target"] = c.target;
  json["rate_hz"] = c.rate_hz;
  json["robot_fault"] = d.robot_fault;
  json["bring_up"] = d.bring_up;
  for (const DeployedSequence& s : d.sequences) json["sequences"].push_back(sequence_json(s));
  if (dry_run)
    for (const SequenceMetrics& m : eval.sequences)
      json["eval"].push_back({{"name", m.name}, {"T_err_cm", 100 * m.translation_error}, {"R_err_rad", m.rotation_error},
                              {"success", m.success}});

  // Robustness: the dry run again at each perception level, one kind at a time.
  const std::vector<std::pair<std::string, const std::vector<double>*>> sweeps = {
      {"position_noise", &c.sweep_position_noise}, {"latency", &c.sweep_latency}, {"dropout", &c.sweep_dropout}};
  bool swept = false;
  std::ostringstream robust;
  long levels_total = 0, levels_done = 0;
  for (const auto& sweep : sweeps) levels_total += dry_run ? static_cast<long>(sweep.second->size()) : 0;
  Progress progress("robustness sweep", levels_total, "levels");
  for (const auto& [kind, levels] : sweeps) {
    if (!dry_run || levels->empty()) continue;
    if (!swept) {
      robust << "\nrobustness (dry run, simulated perception; one kind varied at a time)\n"
             << std::left << std::setw(16) << "perception" << std::right << std::setw(9) << "level" << std::setw(6)
             << "seqs" << std::setw(11) << "T_err(cm)" << std::setw(8) << "R_err" << std::setw(8) << "succ20"
             << std::setw(8) << "succ40" << std::setw(8) << "held%" << std::setw(9) << "stopped" << "\n";
      swept = true;
    }
    for (double level : *levels) {
      DeployOptions o = options;
      o.show_progress = false;
      o.perception_options[kind] = number(level, 6);
      const fs::path dir = run_dir / "sweep" / (kind + "_" + number(level, 4));
      const DeployResult r = deploy(e, refs, sequences, controller, host, dir.string(), o);
      const SplitMetrics s = summarise_every("all", r.eval.sequences);
      std::size_t held = 0, cycles = 0, stopped = 0;
      for (const DeployedSequence& q : r.sequences) held += q.held_cycles, cycles += q.cycles, stopped += !q.stopped.empty();
      const double held_percent = cycles ? 100.0 * static_cast<double>(held) / static_cast<double>(cycles) : 0.0;
      robust << std::left << std::setw(16) << kind << std::right << std::setw(9) << number(level, 4) << std::setw(6)
             << s.sequences << std::setw(11) << number(100 * s.translation_error, 2) << std::setw(8)
             << number(s.rotation_error, 3) << std::setw(8) << number(s.success_rate[0], 1) << std::setw(8)
             << number(s.success_rate[1], 1) << std::setw(8) << number(held_percent, 1) << std::setw(9) << stopped << "\n";
      progress.update(++levels_done);
      json["robustness"].push_back({{"perception", kind}, {"level", level}, {"sequences", s.sequences},
                                    {"T_err_cm", 100 * s.translation_error}, {"R_err_rad", s.rotation_error},
                                    {"success_percent", s.success_rate}, {"held_percent", held_percent},
                                    {"stopped", stopped}});
    }
  }
  if (levels_total > 0) progress.finish();
  table << robust.str();

  // The summary is staged and committed together; the cycle logs were written as they ran.
  RunOutputs out(run_dir);
  write_run_config(out, e.config);
  out.write("deploy.json", json.dump(2) + "\n");
  out.write("deploy.txt", table.str());
  out.write("metrics.json", metrics_json(d.eval, e));
  std::vector<const Reference*> logged;
  for (const Reference* r : sequences)
    if (d.eval.trajectories.count(r->name)) logged.push_back(r);
  write_run_recording(out, d.eval, refs, logged);
  write_viewer(e, out);
  write_report(out);
  out.commit();
  std::cout << table.str() << "results in " << run_dir.string()
            << "/ (deploy.txt, deploy.json, cycles/*.csv, viewer.html, report.html, rollouts.h5)\n";
  return d.robot_fault.empty() ? 0 : 3;
}

}  // namespace dt::cli
