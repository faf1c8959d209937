// A simulated arm: the wrist interface (the 6 floating-base DoF the controller drives) for dry runs
// and tests, standing in for an arm such as the paper's Franka under a Cartesian controller. It is
// ideal: it reports the last pose commanded (first the `home` pose), so the dry run's simulated
// hand gets the wrist the controller asked for. A real arm plugin exposes the same 6 values.
//
// Options: home (x,y,z,roll,pitch,yaw; default 0,0,0.2,0,0,0).
#include <dextrack/dt_robot.h>
#include <dextrack/sdk.hpp>

#include <array>
#include <cmath>
#include <memory>
#include <sstream>

namespace {

using dt::sdk::Error;

enum class Lifecycle { unconfigured, inactive, active };

struct Arm {
  std::array<double, 6> pose{0, 0, 0.2, 0, 0, 0};
  Lifecycle state = Lifecycle::unconfigured;
};

Arm& self(dt_robot* r) { return *reinterpret_cast<Arm*>(dt::sdk::require_ptr(r, "robot")); }

dt_status create(const dt_robot_spec* spec_in, dt_robot** out) {
  return dt::sdk::guard([&] {
    const dt_robot_spec spec = dt::sdk::read_struct(dt::sdk::require_ptr(spec_in, "spec"));
    dt::sdk::require_ptr(out, "out");
    auto a = std::make_unique<Arm>();
    for (uint32_t i = 0; i < spec.option_count; ++i) {
      const std::string key = spec.options[i].key, value = spec.options[i].value;
      if (key != "home") throw Error(DT_ERROR_INVALID_ARGUMENT, "unknown option '" + key + "' (known: home)");
      std::stringstream s(value);
      std::string item;
      std::size_t n = 0;
      while (std::getline(s, item, ',')) {
        char* end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        if (n >= 6 || end == item.c_str() || !std::isfinite(v))
          throw Error(DT_ERROR_INVALID_ARGUMENT, "option home: expected 6 numbers x,y,z,roll,pitch,yaw, got '" + value + "'");
        a->pose[n++] = v;
      }
      if (n != 6) throw Error(DT_ERROR_INVALID_ARGUMENT, "option home: expected 6 numbers, got " + std::to_string(n));
    }
    *out = reinterpret_cast<dt_robot*>(a.release());
  });
}

void destroy(dt_robot* r) { delete reinterpret_cast<Arm*>(r); }

dt_status info(dt_robot* r, dt_robot_info* out) {
  return dt::sdk::guard([&] {
    self(r);
    dt_robot_info i = dt::sdk::init_struct<dt_robot_info>(DT_ROBOT_INFO_VERSION);
    i.joint_count = 0;
    i.wrist_dof = 6;
    *dt::sdk::require_ptr(out, "out") = i;
  });
}

dt_status transition(dt_robot* r, Lifecycle from, Lifecycle to, const char* what) {
  return dt::sdk::guard([&] {
    Arm& a = self(r);
    if (a.state != from) throw Error(DT_ERROR_INVALID_ARGUMENT, std::string(what) + " in the wrong lifecycle state");
    a.state = to;
  });
}
dt_status configure(dt_robot* r) { return transition(r, Lifecycle::unconfigured, Lifecycle::inactive, "configure"); }
dt_status activate(dt_robot* r) { return transition(r, Lifecycle::inactive, Lifecycle::active, "activate"); }
dt_status deactivate(dt_robot* r) { return transition(r, Lifecycle::active, Lifecycle::inactive, "deactivate"); }
dt_status cleanup(dt_robot* r) { return transition(r, Lifecycle::inactive, Lifecycle::unconfigured, "cleanup"); }
dt_status safe_stop(dt_robot* r) {
  return dt::sdk::guard([&] {
    Arm& a = self(r);
    if (a.state == Lifecycle::active) a.state = Lifecycle::inactive;  // stays where it is
  });
}

dt_status read(dt_robot* r, double* positions, uint32_t count) {
  return dt::sdk::guard([&] {
    Arm& a = self(r);
    if (a.state == Lifecycle::unconfigured) throw Error(DT_ERROR_INVALID_ARGUMENT, "read before configure");
    if (count != 6 || positions == nullptr) throw Error(DT_ERROR_INVALID_ARGUMENT, "read: expected 6 values");
    for (int k = 0; k < 6; ++k) positions[k] = a.pose[static_cast<std::size_t>(k)];
  });
}

dt_status write(dt_robot* r, const double* targets, uint32_t count) {
  return dt::sdk::guard([&] {
    Arm& a = self(r);
    if (a.state != Lifecycle::active) throw Error(DT_ERROR_INVALID_ARGUMENT, "write in the wrong lifecycle state");
    if (count != 6 || targets == nullptr) throw Error(DT_ERROR_INVALID_ARGUMENT, "write: expected 6 values");
    for (int k = 0; k < 6; ++k) a.pose[static_cast<std::size_t>(k)] = targets[k];
  });
}

dt_robot_vtable make_vtable() {
  using dt::sdk::guarded;
  auto v = dt::sdk::init_struct<dt_robot_vtable>(DT_ROBOT_VTABLE_VERSION);
  v.last_error = dt::sdk::last_error;
  v.create = guarded<&create>;
  v.destroy = dt::sdk::guarded_void<&destroy>;
  v.info = guarded<&info>;
  v.configure = guarded<&configure>;
  v.activate = guarded<&activate>;
  v.deactivate = guarded<&deactivate>;
  v.cleanup = guarded<&cleanup>;
  v.safe_stop = guarded<&safe_stop>;
  v.read = guarded<&read>;
  v.write = guarded<&write>;
  return v;  // no stand-in: the arm is simulated already
}

const dt_robot_vtable kVtable = make_vtable();
const dt_plugin_descriptor kDescriptor = dt::sdk::descriptor(
    DT_KIND_ROBOT, "dextrack.robot.simulated_arm", "1.0.0",
    "an ideal arm carrying the hand (the 6 wrist DoF) for dry runs: reports the pose it was sent", 0, &kVtable);

}  // namespace

DT_DEFINE_PLUGIN(&kDescriptor)
