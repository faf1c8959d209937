#include "core/report/report.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/common/error.hpp"
#include "core/learning/train.hpp"
#include "core/report/page.hpp"

namespace dt {
namespace fs = std::filesystem;
namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

std::string number(const nlohmann::json& v, int precision) {
  if (!v.is_number()) return "-";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v.get<double>();
  return s.str();
}

// train.csv -> columns by name (NaN where a cell is empty or nan).
nlohmann::json training_curves(const fs::path& path) {
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  std::vector<std::string> names;
  std::stringstream hs(header);
  for (std::string name; std::getline(hs, name, ',');) names.push_back(name);
  nlohmann::json columns;
  std::string line;
  std::size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    std::stringstream ls(line);
    std::size_t k = 0;
    for (std::string cell; std::getline(ls, cell, ',') && k < names.size(); ++k) {
      if (train_csv_text_column(names[k])) continue;
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str()) throw InputError(path.string() + ":" + std::to_string(row) + ": '" + cell + "' in column " + names[k] + " is not a number");
      columns[names[k]].push_back(std::isfinite(v) ? nlohmann::json(v) : nlohmann::json());
    }
    if (k != names.size()) throw InputError(path.string() + ":" + std::to_string(row) + ": expected " + std::to_string(names.size()) + " columns");
  }
  return columns;
}

}  // namespace

namespace {

// Every sequence, sortable by any column (report.js), each linked to itself in the viewer.
void sequences_table(std::ostream& body, const nlohmann::json& sequences, bool viewer) {
  body << "<h2>Sequences</h2>\n<p>" << sequences.size()
       << " sequences; click a column to sort" << (viewer ? ", a name to watch it in the viewer" : "")
       << "; success at the first threshold</p>\n<table class=\"sortable\" id=\"sequences\"><tr><th>sequence</th>"
          "<th>split</th><th>object</th><th>motion</th><th>frames</th><th>tracked</th><th>outcome</th>"
          "<th>T_err (cm)</th><th>R_err (rad)</th><th>E_wrist</th><th>E_finger</th><th>success</th></tr>\n";
  for (const nlohmann::json& q : sequences) {
    const std::string name = q.value("name", std::string("?"));
    const nlohmann::json success = q.value("success", nlohmann::json::array());
    body << "<tr><td style=\"text-align:left\">"
         << (viewer ? "<a href=\"viewer.html#sequence=" + escape(name) + "\">" + escape(name) + "</a>" : escape(name))
         << "</td><td>" << escape(q.value("split", std::string())) << "</td><td>" << escape(q.value("object", std::string()))
         << "</td><td>" << escape(q.value("motion", std::string())) << "</td><td>"
         << number(q.value("frames", nlohmann::json()), 0) << "</td><td>" << number(q.value("tracked_frames", nlohmann::json()), 0)
         << "</td><td>" << escape(q.value("outcome", std::string())) << "</td><td>"
         << number(q.value("T_err_cm", nlohmann::json()), 2) << "</td><td>" << number(q.value("R_err_rad", nlohmann::json()), 4)
         << "</td><td>" << number(q.value("E_wrist", nlohmann::json()), 4) << "</td><td>"
         << number(q.value("E_finger", nlohmann::json()), 4) << "</td><td>"
         << (!success.empty() && success[0].get<bool>() ? "yes" : "no") << "</td></tr>\n";
  }
  body << "</table>\n";
}

}  // namespace

std::string write_report(RunOutputs& out) {
  const fs::path& dir = out.dir();
  const std::string script = bundled_script("report.js", "DEXTRACK_REPORT_JS");
  nlohmann::json data;
  std::ostringstream body;
  body << "<h1>" << escape(dir.filename().string()) << "</h1>\n<p class=\"links\">";
  for (const char* f : {"viewer.html", "metrics.json", "metrics.txt", "train.csv", "robustness.txt", "config.yaml",
                        "events.out.tfevents.dextrack", "rollouts.h5", "demonstrations.h5"})
    if (out.exists(f)) body << "<a href=\"" << f << "\">" << f << "</a> ";
  if (out.exists("frames")) body << "<a href=\"frames/\">rendered frames</a> ";
  body << "</p>\n";
  // The checkpoints (a training run's, or the one an eval ran), and the export of one.
  std::vector<std::string> checkpoints;
  for (const char* f : {"best.ckpt", "last.ckpt"})
    if (out.exists(f)) checkpoints.push_back(f);
  const nlohmann::json metrics =
      out.exists("metrics.json") ? read_json_file(out.path("metrics.json")) : nlohmann::json();
  if (!metrics.is_null()) {  // an eval of a policy names its checkpoint
    const nlohmann::json& m = metrics;
    if (m.contains("checkpoint") && fs::exists(m["checkpoint"].get<std::string>())) {
      const std::string link = fs::relative(fs::absolute(m["checkpoint"].get<std::string>()), fs::absolute(dir)).string();
      if (std::find(checkpoints.begin(), checkpoints.end(), link) == checkpoints.end()) checkpoints.push_back(link);
    }
  }
  if (!checkpoints.empty() || out.exists("export")) {
    body << "<p class=\"links\">checkpoints: ";
    for (const std::string& c : checkpoints) body << "<a href=\"" << escape(c) << "\">" << escape(c) << "</a> ";
    if (out.exists("export/policy.pt"))
      body << "exported: <a href=\"export/policy.pt\">policy.pt</a> <a href=\"export/policy.json\">policy.json</a>";
    body << "</p>\n";
  }

  if (!metrics.is_null()) {
    const nlohmann::json& m = metrics;
    body << "<h2>Metrics: " << escape(m.value("controller", std::string("?"))) << " on " << escape(m.value("physics", std::string("?")))
         << ", " << escape(m.value("hand", std::string("?"))) << "</h2>\n<p>medians per split; success in %; references "
         << escape(m.value("references", std::string("?")))
         << "; floor: the object left at its first pose with the hand on the reference, which a result must clear; "
            "ended: sequences that ended early (terminated, fell, diverged), each a failure</p>\n"
            "<table><tr><th>split</th><th>method</th><th>sequences</th><th>ended</th><th>R_err (rad)</th>"
         << "<th>T_err (cm)</th><th>E_wrist</th><th>E_finger</th>";
    const nlohmann::json thresholds = m.value("success_thresholds", nlohmann::json::array());
    for (const auto& t : thresholds) body << "<th>success " << escape(t.get<std::string>()) << "</th>";
    body << "</tr>\n";
    data["thresholds"] = thresholds;
    data["splits"] = nlohmann::json::array();
    const auto row = [&](const std::string& split, const std::string& method, const nlohmann::json& s) {
      long ended = 0;
      if (s.contains("ended_early"))
        for (const nlohmann::json& n : s["ended_early"]) ended += n.get<long>();
      body << "<tr><td>" << escape(split) << "</td><td>" << escape(method) << "</td><td>"
           << number(s.value("sequences", nlohmann::json()), 0) << "</td><td>" << ended << "</td><td>"
           << number(s.value("R_err_rad", nlohmann::json()), 4) << "</td><td>" << number(s.value("T_err_cm", nlohmann::json()), 2)
           << "</td><td>" << number(s.value("E_wrist", nlohmann::json()), 4) << "</td><td>"
           << number(s.value("E_finger", nlohmann::json()), 4) << "</td>";
      for (const auto& r : s.value("success_percent", nlohmann::json::array())) body << "<td>" << number(r, 2) << "</td>";
      body << "</tr>\n";
    };
    const nlohmann::json floor = m.value("floor", nlohmann::json::object());
    if (m.contains("splits"))
      for (const auto& [split, s] : m["splits"].items()) {
        row(split, m.value("controller", std::string("?")), s);
        if (floor.contains(split)) row("", "floor (static object)", floor[split]);
        data["splits"].push_back({{"split", split},
                                  {"success", s.value("success_percent", nlohmann::json::array())},
                                  {"floor", floor.contains(split) ? floor[split].value("success_percent", nlohmann::json::array())
                                                                  : nlohmann::json::array()}});
      }
    body << "</table>\n";
    const nlohmann::json sequences = m.value("sequences", nlohmann::json::array());
    if (!sequences.empty()) sequences_table(body, sequences, out.exists("viewer.html"));
  }
  if (out.exists("robustness.txt"))
    body << "<h2>Robustness</h2>\n<pre>" << escape(read_text(out.path("robustness.txt"))) << "</pre>\n";
  if (out.exists("train.csv")) {
    const nlohmann::json t = training_curves(out.path("train.csv"));
    for (const char* key : {"transitions", "mean_reward", "episode_success", "val_success", "policy_loss", "value_loss",
                            "imitation_loss"})
      if (!t.contains(key)) throw InputError(out.path("train.csv") + ": no column '" + key + "'");
    data["training"] = t;
    body << "<h2>Training</h2>\n<p>" << t["transitions"].size() << " iterations, "
         << number(t["transitions"].back(), 0) << " transitions</p>\n";
  }
  body << "<h2>Plots</h2>\n<div id=\"plots\"></div>\n";
  for (const char* f : {"plots/training.svg", "plots/splits.svg", "plots/training.png", "plots/splits.png"})
    if (out.exists(f)) body << "<p><img src=\"" << f << "\" style=\"max-width:100%\"></p>\n";  // tools/plot_run.py
  if (out.exists("config.yaml"))
    body << "<h2>Config</h2>\n<pre>" << escape(read_text(out.path("config.yaml"))) << "</pre>\n";

  std::ostringstream html;
  html << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>dextrack report: " << escape(dir.filename().string())
       << "</title><style>\nbody{font:14px system-ui,sans-serif;margin:20px;color:#222;max-width:1200px}\n"
          "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}\n"
          "pre{background:#f4f4f0;padding:8px;overflow:auto;max-height:400px}figure{display:inline-block;margin:6px}\n"
          ".links a{margin-right:12px}table.sortable th{cursor:pointer}\n</style></head><body>\n"
       << body.str() << "<script type=\"application/json\" id=\"dextrack-report\">" << inline_json(data) << "</script>\n<script>\n"
       << script << "\n</script>\n</body></html>\n";
  out.write("report.html", html.str());
  return (dir / "report.html").string();
}

std::string write_report(const std::string& run_dir) {
  RunOutputs out(run_dir);
  const std::string page = write_report(out);
  out.commit();
  return page;
}

}  // namespace dt
