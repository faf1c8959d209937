// Builds the engine-neutral scene: the hand from its plugin's URDF (urdfdom) behind DexTrack's
// 6-joint floating wrist, the object and the table from the config.
#pragma once

#include "core/config/config.hpp"
#include "core/scene/hand_description.hpp"
#include "core/scene/object_model.hpp"
#include "core/scene/scene.hpp"

namespace dt {

// The hand's description with the config's gain overrides applied.
HandDescription with_overrides(HandDescription hand, const HandConfig& config);

// Throws InputError (bad URDF, missing joint or link, bad mesh) naming what is wrong.
// The object comes from config.object, or is given (references bring their own objects).
Scene build_scene(const HandDescription& hand, const SceneConfig& config);
Scene build_scene(const HandDescription& hand, const SceneConfig& config, const ObjectModel& object,
                  const Pose& object_pose);

// Names of the 6 wrist DoF, then the finger joints: the hand DoF order.
std::vector<std::string> dof_names(const HandDescription& hand);

}  // namespace dt
