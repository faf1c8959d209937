#include "core/scene/object_catalog.hpp"

#include <dextrack/dt_scene.h>

#include "core/common/error.hpp"

namespace dt {
namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

ObjectPart part(int type, const Eigen::Vector3d& size, const Eigen::Vector3d& pos = Eigen::Vector3d::Zero(),
                const Eigen::Quaterniond& rot = Eigen::Quaterniond::Identity()) {
  ObjectPart p;
  p.type = type;
  p.size = size;
  p.pose = {pos, rot};
  return p;
}

// Capsules and cylinders run along z; lying tools along x.
const Eigen::Quaterniond kAlongX(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));

}  // namespace

const std::vector<std::string>& seen_categories() {
  static const std::vector<std::string> c = {"box", "cylinder", "sphere", "rod", "hammer"};
  return c;
}

const std::vector<std::string>& novel_categories() {
  static const std::vector<std::string> c = {"plate", "shovel", "spoon"};
  return c;
}

ObjectModel make_object(const std::string& category, const std::string& id, double density, std::mt19937_64& rng) {
  ObjectModel o;
  o.id = id;
  o.category = category;
  o.density = density;
  const double handle_r = uniform(rng, 0.011, 0.015), handle_h = uniform(rng, 0.055, 0.075);
  if (category == "box") {
    o.parts.push_back(part(DT_GEOM_BOX, Eigen::Vector3d(uniform(rng, 0.02, 0.035), uniform(rng, 0.02, 0.035),
                                                        uniform(rng, 0.02, 0.035))));
  } else if (category == "cylinder") {
    o.parts.push_back(part(DT_GEOM_CYLINDER, Eigen::Vector3d(uniform(rng, 0.024, 0.034), uniform(rng, 0.04, 0.065), 0)));
  } else if (category == "sphere") {
    o.parts.push_back(part(DT_GEOM_SPHERE, Eigen::Vector3d(uniform(rng, 0.028, 0.038), 0, 0)));
  } else if (category == "rod") {
    o.parts.push_back(part(DT_GEOM_CAPSULE, Eigen::Vector3d(uniform(rng, 0.012, 0.018), uniform(rng, 0.06, 0.09), 0),
                           Eigen::Vector3d::Zero(), kAlongX));
  } else if (category == "hammer") {
    o.parts.push_back(part(DT_GEOM_CAPSULE, Eigen::Vector3d(handle_r, handle_h, 0), Eigen::Vector3d::Zero(), kAlongX));
    const Eigen::Vector3d head(uniform(rng, 0.014, 0.02), uniform(rng, 0.03, 0.04), uniform(rng, 0.016, 0.022));
    o.parts.push_back(part(DT_GEOM_BOX, head, Eigen::Vector3d(handle_h + handle_r + head.x() - 0.005, 0, 0)));
  } else if (category == "plate") {
    o.parts.push_back(part(DT_GEOM_BOX, Eigen::Vector3d(uniform(rng, 0.05, 0.065), uniform(rng, 0.03, 0.04),
                                                        uniform(rng, 0.008, 0.012))));
  } else if (category == "shovel") {
    o.parts.push_back(part(DT_GEOM_CAPSULE, Eigen::Vector3d(handle_r, handle_h, 0), Eigen::Vector3d::Zero(), kAlongX));
    const Eigen::Vector3d blade(uniform(rng, 0.035, 0.045), uniform(rng, 0.03, 0.04), 0.004);
    o.parts.push_back(part(DT_GEOM_BOX, blade, Eigen::Vector3d(handle_h + blade.x(), 0, blade.z() - handle_r)));
  } else if (category == "spoon") {
    const double r = 0.009;
    o.parts.push_back(part(DT_GEOM_CAPSULE, Eigen::Vector3d(r, handle_h, 0), Eigen::Vector3d::Zero(), kAlongX));
    const double bowl = uniform(rng, 0.02, 0.026);
    o.parts.push_back(part(DT_GEOM_SPHERE, Eigen::Vector3d(bowl, 0, 0), Eigen::Vector3d(handle_h + bowl, 0, bowl - r)));
  } else {
    throw ConfigError("unknown object category '" + category + "'");
  }
  return o;
}

}  // namespace dt
