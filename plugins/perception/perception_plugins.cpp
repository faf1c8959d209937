// Two object-pose sources (dt_perception.h):
//
// dextrack.perception.simulated — the true pose of a running simulation (fed by the host each
//   cycle) made as imperfect as a real estimator: Gaussian position and rotation noise, latency,
//   dropouts, outliers and an optional blackout. For testing robustness before hardware.
//   Options (all default 0): position_noise (m, 1-sigma per axis), rotation_noise (rad, 1-sigma per
//   axis of a rotation vector), latency (s), dropout (probability that a cycle brings nothing),
//   outliers (probability of an estimate off by outlier_distance, default 0.05 m, in a random
//   direction), blackout_after (s; from then on nothing; default -1 = never).
//
// dextrack.perception.udp — poses arriving as UDP datagrams, the way an external estimator such
//   as FoundationPose would publish them. Options: port (required), bind (default 127.0.0.1).
//   One datagram = one estimate, 88 bytes, little-endian (docs in README, "Perception"):
//     0  char[4] "DTPO"      4  u16 version (1)   6  u16 flags (bit 0: valid)
//     8  u64 sequence (increasing; older or repeated ones are ignored)
//     16 f64 age_s: how long before sending the image was taken (the estimator's latency)
//     24 f64[7] pose: x y z (m), qw qx qy qz      80 f64 confidence in [0, 1]
//   A datagram of another size, magic, version or with non-finite numbers is dropped and counted.
#include <arpa/inet.h>
#include <dextrack/dt_perception.h>
#include <dextrack/sdk.hpp>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <memory>
#include <random>
#include <sstream>

namespace {

using dt::sdk::Error;

double parse_double(const std::string& key, const std::string& value, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end == value.c_str() || *end != '\0' || !(v >= lo && v <= hi))
  {
    std::ostringstream m;
    m << "option " << key << ": expected a number in [" << lo << ", " << hi << "], got '" << value << "'";
    throw Error(DT_ERROR_INVALID_ARGUMENT, m.str());
  }
  return v;
}

void normalise(double* q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int k = 0; k < 4; ++k) q[k] /= n;
}

// q <- exp(v / 2) * q, v a rotation vector.
void rotate(double* q, const double* v) {
  const double angle = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (angle < 1e-15) return;
  const double s = std::sin(angle / 2) / angle, w = std::cos(angle / 2);
  const double a[4] = {w, v[0] * s, v[1] * s, v[2] * s}, b[4] = {q[0], q[1], q[2], q[3]};
  q[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  q[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  q[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  q[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  normalise(q);
}

dt_pose_estimate empty_estimate() {
  dt_pose_estimate e = dt::sdk::init_struct<dt_pose_estimate>(DT_POSE_ESTIMATE_VERSION);
  e.pose[3] = 1;
  return e;
}

// --- simulated ------------------------------------------------------------------------------------

struct Simulated {
  double position_noise = 0, rotation_noise = 0, latency = 0, dropout = 0, outliers = 0, outlier_distance = 0.05;
  double blackout_after = -1;
  std::mt19937_64 rng;
  struct Sample {
    double time;
    double pose[7];
  };
  std::deque<Sample> truth;  // oldest first
  double last_stamp = -1e300;
  uint64_t sequence = 0;
};

void sim_create(const dt_perception_spec* spec_in, dt_perception** out) {
  const dt_perception_spec spec = dt::sdk::read_struct(dt::sdk::require_ptr(spec_in, "spec"));
  dt::sdk::require_ptr(out, "out");
  auto s = std::make_unique<Simulated>();
  s->rng.seed(spec.seed);
  for (uint32_t i = 0; i < spec.option_count; ++i) {
    const std::string key = spec.options[i].key, value = spec.options[i].value;
    if (key == "position_noise") s->position_noise = parse_double(key, value, 0, 10);
    else if (key == "rotation_noise") s->rotation_noise = parse_double(key, value, 0, 10);
    else if (key == "latency") s->latency = parse_double(key, value, 0, 10);
    else if (key == "dropout") s->dropout = parse_double(key, value, 0, 1);
    else if (key == "outliers") s->outliers = parse_double(key, value, 0, 1);
    else if (key == "outlier_distance") s->outlier_distance = parse_double(key, value, 0, 10);
    else if (key == "blackout_after") s->blackout_after = parse_double(key, value, -1, 1e9);
    else
      throw Error(DT_ERROR_INVALID_ARGUMENT, "unknown option '" + key +
                                                 "' (known: position_noise, rotation_noise, latency, dropout, "
                                                 "outliers, outlier_distance, blackout_after)");
  }
  *out = reinterpret_cast<dt_perception*>(s.release());
}

Simulated& sim(dt_perception* p) { return *reinterpret_cast<Simulated*>(dt::sdk::require_ptr(p, "source")); }
void sim_destroy(dt_perception* p) { delete reinterpret_cast<Simulated*>(p); }

void sim_feed(dt_perception* p, double now, const double* pose7) {
  Simulated& s = sim(p);
  dt::sdk::require_ptr(pose7, "pose");
  Simulated::Sample sample{now, {}};
  std::copy(pose7, pose7 + 7, sample.pose);
  s.truth.push_back(sample);
  // Keep one sample older than the latency window: that is the one the next poll can return.
  while (s.truth.size() > 2 && s.truth[1].time <= now - s.latency) s.truth.pop_front();
}

void sim_poll(dt_perception* p, double now, dt_pose_estimate* out) {
  Simulated& s = sim(p);
  dt::sdk::require_ptr(out, "out");
  *out = empty_estimate();
  std::uniform_real_distribution<double> uniform(0, 1);
  std::normal_distribution<double> normal(0, 1);
  // Draw the same numbers every cycle whatever happens, so a level changes only what it changes.
  const double u_drop = uniform(s.rng), u_out = uniform(s.rng);
  double n[6], dir[3];
  for (double& v : n) v = normal(s.rng);
  for (double& v : dir) v = normal(s.rng);
  if (s.blackout_after >= 0 && now >= s.blackout_after) return;
  if (u_drop < s.dropout) return;
  const Simulated::Sample* seen = nullptr;  // the newest sample at least `latency` old
  for (const auto& sample : s.truth)
    if (sample.time <= now - s.latency + 1e-9) seen = &sample;
  if (seen == nullptr || seen->time <= s.last_stamp) return;
  s.last_stamp = seen->time;
  out->valid = 1;
  out->sequence = ++s.sequence;
  out->stamp_s = seen->time;
  std::copy(seen->pose, seen->pose + 7, out->pose);
  for (int k = 0; k < 3; ++k) out->pose[k] += s.position_noise * n[k];
  const double v[3] = {s.rotation_noise * n[3], s.rotation_noise * n[4], s.rotation_noise * n[5]};
  rotate(out->pose + 3, v);
  if (u_out < s.outliers) {
    const double len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    for (int k = 0; k < 3; ++k) out->pose[k] += s.outlier_distance * dir[k] / len;
  }
  out->confidence = 1;
  out->position_std = s.position_noise;
  out->rotation_std = s.rotation_noise;
}

const dt_perception_vtable kSimulatedVtable = [] {
  auto v = dt::sdk::init_struct<dt_perception_vtable>(DT_PERCEPTION_VTABLE_VERSION);
  v.last_error = dt::sdk::last_error;
  v.create = dt::sdk::guarded<&sim_create>;
  v.destroy = dt::sdk::guarded_void<&sim_destroy>;
  v.poll = dt::sdk::guarded<&sim_poll>;
  v.feed_truth = dt::sdk::guarded<&sim_feed>;
  return v;
}();
const dt_plugin_descriptor kSimulated = dt::sdk::descriptor(
    DT_KIND_PERCEPTION, "dextrack.perception.simulated", "1.0.0",
    "the simulation's object pose with noise, latency, dropouts and outliers", DT_PERCEPTION_CAP_NEEDS_TRUTH,
    &kSimulatedVtable);

// --- UDP ------------------------------------------------------------------------------------------

constexpr std::size_t kDatagramSize = 88;

struct Udp {
  int fd = -1;
  uint64_t last_sequence = 0;
  uint64_t rejected = 0;
  ~Udp() {
    if (fd >= 0) ::close(fd);
  }
};

template <class T>
T load_le(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));  // the hosts we build for are little-endian
  return v;
}

void udp_create(const dt_perception_spec* spec_in, dt_perception** out) {
  const dt_perception_spec spec = dt::sdk::read_struct(dt::sdk::require_ptr(spec_in, "spec"));
  dt::sdk::require_ptr(out, "out");
  std::string bind_address = "127.0.0.1";
  int port = -1;
  for (uint32_t i = 0; i < spec.option_count; ++i) {
    const std::string key = spec.options[i].key, value = spec.options[i].value;
    if (key == "port") port = static_cast<int>(parse_double(key, value, 1, 65535));
    else if (key == "bind") bind_address = value;
    else throw Error(DT_ERROR_INVALID_ARGUMENT, "unknown option '" + key + "' (known: port, bind)");
  }
  if (port < 0) throw Error(DT_ERROR_INVALID_ARGUMENT, "option port is required");
  auto u = std::make_unique<Udp>();
  u->fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
  if (u->fd < 0) throw Error(DT_ERROR_GENERIC, std::string("socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (::inet_pton(AF_INET, bind_address.c_str(), &a.sin_addr) != 1)
    throw Error(DT_ERROR_INVALID_ARGUMENT, "option bind: '" + bind_address + "' is not an IPv4 address");
  if (::bind(u->fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0)
    throw Error(DT_ERROR_GENERIC, "bind " + bind_address + ":" + std::to_string(port) + ": " + std::strerror(errno));
  *out = reinterpret_cast<dt_perception*>(u.release());
}

void udp_destroy(dt_perception* p) { delete reinterpret_cast<Udp*>(p); }

void udp_poll(dt_perception* p, double now, dt_pose_estimate* out) {
  Udp& u = *reinterpret_cast<Udp*>(dt::sdk::require_ptr(p, "source"));
  dt::sdk::require_ptr(out, "out");
  *out = empty_estimate();
  unsigned char buffer[kDatagramSize + 1];
  for (;;) {  // drain the socket; the newest estimate wins
    const ssize_t n = ::recv(u.fd, buffer, sizeof(buffer), 0);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    if (n < 0) throw Error(DT_ERROR_GENERIC, std::string("udp receive: ") + std::strerror(errno));
    bool ok = static_cast<std::size_t>(n) == kDatagramSize && std::memcmp(buffer, "DTPO", 4) == 0 &&
              load_le<uint16_t>(buffer + 4) == 1;
    double values[9];
    for (int k = 0; ok && k < 9; ++k) {
      values[k] = load_le<double>(buffer + 16 + 8 * k);
      ok = std::isfinite(values[k]);
    }
    const double qn = ok ? std::sqrt(values[4] * values[4] + values[5] * values[5] + values[6] * values[6] +
                                     values[7] * values[7])
                         : 0;
    const double confidence = ok ? load_le<double>(buffer + 80) : 0;
    ok = ok && qn > 1e-6 && std::isfinite(confidence) && values[0] >= 0;
    if (!ok) {
      if (u.rejected++ == 0) dt::sdk::log(DT_LOG_WARNING, "dextrack.perception.udp", "dropped a malformed datagram");
      continue;
    }
    const uint64_t sequence = load_le<uint64_t>(buffer + 8);
    if (sequence <= u.last_sequence) continue;  // late or repeated
    u.last_sequence = sequence;
    const uint16_t flags = load_le<uint16_t>(buffer + 6);
    dt_pose_estimate e = empty_estimate();
    e.valid = (flags & 1u) ? 1 : 0;
    e.sequence = sequence;
    e.stamp_s = now - values[0];
    for (int k = 0; k < 7; ++k) e.pose[k] = values[1 + k] / (k >= 3 ? qn : 1.0);
    e.confidence = std::min(1.0, std::max(0.0, confidence));
    *out = e;
  }
}

const dt_perception_vtable kUdpVtable = [] {
  auto v = dt::sdk::init_struct<dt_perception_vtable>(DT_PERCEPTION_VTABLE_VERSION);
  v.last_error = dt::sdk::last_error;
  v.create = dt::sdk::guarded<&udp_create>;
  v.destroy = dt::sdk::guarded_void<&udp_destroy>;
  v.poll = dt::sdk::guarded<&udp_poll>;
  return v;  // no feed_truth: it measures, it is not fed
}();
const dt_plugin_descriptor kUdp = dt::sdk::descriptor(DT_KIND_PERCEPTION, "dextrack.perception.udp", "1.0.0",
                                                      "object poses from UDP datagrams (an external estimator)", 0,
                                                      &kUdpVtable);

}  // namespace

DT_DEFINE_PLUGIN(&kSimulated, &kUdp)
