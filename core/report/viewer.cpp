#include "core/report/viewer.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/common/atomic_file.hpp"
#include "core/common/error.hpp"
#include "core/report/page.hpp"
#include "core/scene/kinematics.hpp"
#include "core/scene/object_sdf.hpp"
#include "core/scene/scene_builder.hpp"

namespace dt {
namespace fs = std::filesystem;
namespace {

constexpr double kTouching = 0.005;  // m: a fingertip this close to the object's surface counts as a contact

// Four decimals (0.1 mm, 1e-4 of a quaternion) keep the page small.
double round4(double v) { return std::round(v * 1e4) / 1e4; }

nlohmann::json geom_json(const Geom& g) {
  nlohmann::json j;
  j["type"] = g.type;
  j["size"] = {round4(g.size.x()), round4(g.size.y()), round4(g.size.z())};
  const Eigen::Quaterniond& q = g.pose.rotation;
  j["pos"] = {round4(g.pose.position.x()), round4(g.pose.position.y()), round4(g.pose.position.z())};
  j["quat"] = {round4(q.w()), round4(q.x()), round4(q.y()), round4(q.z())};
  if (!g.mesh_vertices.empty()) {
    std::vector<double> mesh;
    for (double v : g.mesh_vertices) mesh.push_back(round4(v));
    j["mesh"] = mesh;
  }
  return j;
}

void push_pose(std::vector<double>& out, const Pose& p) {
  const Eigen::Quaterniond& q = p.rotation;
  for (double v : {p.position.x(), p.position.y(), p.position.z(), q.w(), q.x(), q.y(), q.z()}) out.push_back(round4(v));
}

}  // namespace

ReferenceSet read_run_references(const std::string& path, const Experiment& e) {
  if (!fs::exists(path))
    throw InputError(path + ": missing (written by `dextrack eval`; run it on this run directory's config first)");
  ReadOptions options;
  options.fps = 1.0 / (e.scene.timestep_s * e.scene.substeps);
  options.expected_hand = e.hand.plugin_name;
  return read_references(path, options);
}

void write_run_recording(RunOutputs& out, const EvalResult& result, const ReferenceSet& refs,
                         const std::vector<const Reference*>& sequences) {
  ReferenceSet tracked, achieved;
  tracked.hand = achieved.hand = refs.hand;
  tracked.dof_names = achieved.dof_names = refs.dof_names;
  for (const Reference* r : sequences) {
    const auto it = result.trajectories.find(r->name);
    if (it == result.trajectories.end()) throw Error("eval: sequence '" + r->name + "' was not recorded");
    const Trajectory& tr = it->second;
    tracked.sequences.push_back(*r);
    tracked.objects[r->object_id] = refs.object(r->object_id);
    // The rollout as a reference: frame 0 is the reset state (the reference's), then what happened.
    Reference a = *r;
    const std::size_t D = r->dofs, T = 1 + tr.qpos.size() / D;
    a.hand_qpos.assign(r->qpos(0), r->qpos(0) + D);
    a.hand_qpos.insert(a.hand_qpos.end(), tr.qpos.begin(), tr.qpos.end());
    a.object_pos.assign(r->object_pos.begin(), r->object_pos.begin() + 3);
    a.object_quat.assign(r->object_quat.begin(), r->object_quat.begin() + 4);
    for (std::size_t t = 0; t + 1 < T; ++t) {
      const double* o = tr.object.data() + 7 * t;
      a.object_pos.insert(a.object_pos.end(), o, o + 3);
      a.object_quat.insert(a.object_quat.end(), o + 3, o + 7);
    }
    a.mano.clear();
    a.contacts.assign(1, 0.0);  // the reset frame, before any step
    a.contacts.insert(a.contacts.end(), tr.contacts.begin(), tr.contacts.end());
    if (a.contacts.size() != T) a.contacts.clear();  // not recorded
    a.actions.assign(D, 0.0);
    a.actions.insert(a.actions.end(), tr.actions.begin(), tr.actions.end());
    if (a.actions.size() != T * D) a.actions.clear();
    a.rewards.assign(1, 0.0);
    a.rewards.insert(a.rewards.end(), tr.rewards.begin(), tr.rewards.end());
    if (a.rewards.size() != T) a.rewards.clear();
    achieved.sequences.push_back(std::move(a));
  }
  achieved.objects = tracked.objects;
  write_references(out.stage("references.h5"), tracked);
  write_references(out.stage("rollouts.h5"), achieved);
}


namespace {

// One run's part of the page: its hand and its chosen sequences (appended to `sequences`).
nlohmann::json run_json(const ViewedRun& run, const ViewOptions& options, int run_index, nlohmann::json& sequences) {
  const Experiment& e = *run.experiment;
  const std::string& run_dir = run.dir;
  const auto file = [&](const char* name) {  // as the command writing the page sees the run
    return run.outputs ? run.outputs->path(name) : (fs::path(run_dir) / name).string();
  };
  const ReferenceSet refs = read_run_references(file("references.h5"), e);
  const ReferenceSet rollouts = read_run_references(file("rollouts.h5"), e);
  const fs::path metrics_path = file("metrics.json");
  const nlohmann::json metrics = fs::exists(metrics_path) ? read_json_file(metrics_path.string()) : nlohmann::json();
  // Which sequences, in the file's order.
  std::vector<const Reference*> chosen;
  for (const std::string& name : options.sequences) {
    const Reference* r = rollouts.find(name);
    if (!r) throw InputError(file("rollouts.h5") + ": no sequence '" + name + "'");
    chosen.push_back(r);
  }
  for (const Reference& r : rollouts.sequences)
    if (options.sequences.empty() && chosen.size() < options.max_sequences) chosen.push_back(&r);
  if (chosen.empty()) throw InputError(file("rollouts.h5") + ": holds no sequence: nothing to view");

  std::map<std::string, bool> success;
  if (metrics.contains("sequences"))
    for (const auto& s : metrics["sequences"])
      if (s.contains("name") && s.contains("success") && s["success"].is_array() && !s["success"].empty())
        success[s["name"].get<std::string>()] = s["success"][0].get<bool>();

  nlohmann::json j;
  j["dir"] = run_dir;
  j["controller"] = metrics.value("controller", std::string("unknown controller"));
  j["hand"] = e.hand.plugin_name;
  std::vector<int> hand_bodies;
  for (std::size_t b = 0; b < e.scene.bodies.size(); ++b)
    if (e.scene.bodies[b].role == DT_BODY_HAND) hand_bodies.push_back(static_cast<int>(b));
  j["hand_bodies"] = nlohmann::json::array();
  for (int b : hand_bodies) {
    nlohmann::json geoms = nlohmann::json::array();
    for (const Geom& g : e.scene.bodies[static_cast<std::size_t>(b)].geoms) geoms.push_back(geom_json(g));
    j["hand_bodies"].push_back(geoms);
  }
  for (const LinkPoint& tip : e.hand.fingertips) j["fingertips"].push_back(tip.name);

  for (const Reference* a : chosen) {
    const Reference* r = refs.find(a->name);
    if (!r) throw InputError(file("references.h5") + ": no reference for the rollout '" + a->name + "'");
    const ObjectModel& object = rollouts.object(a->object_id);
    const Scene scene = build_scene(e.hand, e.config.scene, object, Pose{});
    const ObjectSdf sdf(object);
    const std::size_t T = std::min(a->frames(), r->frames());
    nlohmann::json s;
    s["run"] = run_index;
    s["name"] = a->name;
    s["split"] = a->split;
    s["success"] = success.count(a->name) ? success[a->name] : false;
    s["frames"] = T;
    s["object_geoms"] = nlohmann::json::array();
    for (const Geom& g : scene.bodies[static_cast<std::size_t>(scene.object_body)].geoms) s["object_geoms"].push_back(geom_json(g));
    std::vector<double> bodies_a, bodies_r, object_a, object_r, object_cm, rotation_deg, tips_mm;
    std::vector<int> contacts;
    for (std::size_t t = 0; t < T; ++t) {
      const Pose oa = a->object_pose(t), orf = r->object_pose(t);
      const std::vector<double> qa(a->qpos(t), a->qpos(t) + a->dofs), qr(r->qpos(t), r->qpos(t) + r->dofs);
      const std::vector<Pose> pa = forward_kinematics(scene, qa, &oa), pr = forward_kinematics(scene, qr, &orf);
      for (int b : hand_bodies) {
        push_pose(bodies_a, pa[static_cast<std::size_t>(b)]);
        push_pose(bodies_r, pr[static_cast<std::size_t>(b)]);
      }
      push_pose(object_a, oa);
      push_pose(object_r, orf);
      object_cm.push_back(round4(100 * (oa.position - orf.position).norm()));
      rotation_deg.push_back(round4(symmetric_rotation_angle(oa.rotation, orf.rotation, r->object_symmetry) * 180 / M_PI));
      int touching = 0;
      for (const LinkPoint& tip : e.hand.fingertips) {
        const Eigen::Vector3d ta = link_point(scene, pa, tip.link, tip.offset), tr = link_point(scene, pr, tip.link, tip.offset);
        tips_mm.push_back(round4(1000 * (ta - tr).norm()));
        touching += sdf(Eigen::Vector3d(oa.rotation.conjugate() * (ta - oa.position))) < kTouching;
      }
      contacts.push_back(a->contacts.empty() ? touching : static_cast<int>(a->contacts[t]));
    }
    s["achieved"] = {{"bodies", bodies_a}, {"object", object_a}};
    s["reference"] = {{"bodies", bodies_r}, {"object", object_r}};
    s["errors"] = {{"object_cm", object_cm}, {"rotation_deg", rotation_deg}, {"fingertips_mm", tips_mm}};
    s["contacts"] = contacts;
    s["contacts_source"] = a->contacts.empty() ? "fingertips within 5 mm of the object's surface"
                                               : "hand-object contact points reported by the engine";
    sequences.push_back(s);
  }
  return j;
}

}  // namespace

std::string write_viewer(const std::vector<ViewedRun>& runs, const ViewOptions& options, const std::string& out) {
  if (runs.empty()) throw Error("view: no run to show");
  const Experiment& first = *runs.front().experiment;
  nlohmann::json j;
  j["fps"] = 1.0 / (first.scene.timestep_s * first.scene.substeps);
  j["table_height"] = first.config.scene.table.height;
  j["runs"] = nlohmann::json::array();
  j["sequences"] = nlohmann::json::array();
  for (std::size_t i = 0; i < runs.size(); ++i)
    j["runs"].push_back(run_json(runs[i], options, static_cast<int>(i), j["sequences"]));

  std::ostringstream html;
  html << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>dextrack viewer</title><style>\n"
          "html,body{height:100%;overflow:hidden}body{margin:0;font:13px system-ui,sans-serif;background:#fafaf7;color:#222}\n"
          "#bar{display:flex;gap:10px;align-items:center;padding:6px 10px;flex-wrap:wrap}\n"
          "#view{width:100%;height:calc(100% - 220px)}#plot{width:100%;height:100px;display:block;cursor:pointer}#view canvas{width:100%;height:100%;display:block}\n"
          "#timeline{flex:1;min-width:200px}#readout{padding:2px 10px;font-family:monospace}\n"
          ".error{color:#b00;font-weight:bold;padding:10px}\n"
          "</style></head><body>\n<div id=\"bar\"><b id=\"title\"></b> sequence <select id=\"sequence\"></select>"
          " beside <select id=\"beside\"><option value=\"\">none</option></select>"
          " <button id=\"play\">pause</button> speed <select id=\"speed\"><option>0.25</option><option>0.5</option>"
          "<option selected>1</option><option>2</option><option>4</option></select>"
          "<input id=\"timeline\" type=\"range\" min=\"0\" max=\"0\" value=\"0\"></div>\n"
          "<div id=\"readout\"></div><canvas id=\"plot\" height=\"100\"></canvas><div id=\"status\"></div>"
          "<div id=\"view\"></div>\n"
          "<p style=\"padding:0 10px;color:#666\">blue: the hand as tracked, orange: the object; green and translucent: "
          "the reference. contacts: <span id=\"contacts-source\"></span>.</p>\n"
       << "<script type=\"application/json\" id=\"dextrack-data\">" << inline_json(j) << "</script>\n"
       << "<script>\n" << bundled_script("viewer.js", "DEXTRACK_VIEWER_JS") << "\n</script>\n</body></html>\n";
  write_file_atomic(out, html.str());
  return out;
}

std::string write_viewer(const Experiment& e, RunOutputs& out, const ViewOptions& options) {
  write_viewer({ViewedRun{&e, out.dir().string(), &out}}, options, out.stage("viewer.html"));
  return (out.dir() / "viewer.html").string();
}

}  // namespace dt
