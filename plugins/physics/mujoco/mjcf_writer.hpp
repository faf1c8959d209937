// Turns the engine-neutral dt_scene into MJCF text that MuJoCo 2.2 compiles. MuJoCo 2.2 has no
// model-editing API, so generated XML (loaded from memory) is how a scene becomes an mjModel.
#pragma once

#include <dextrack/dt_scene.h>

#include <string>
#include <vector>

namespace dt::mujoco {

// Names given to the scene's bodies and hand DoF actuators in the generated model.
std::string body_name(const dt_body& body, int index);
std::string actuator_name(int dof);

// MJCF for the scene. Throws dt::sdk::Error on a scene it cannot express.
std::string write_mjcf(const dt_scene& scene);

// The scene's bodies, copied with their strides resolved.
std::vector<dt_body> scene_bodies(const dt_scene& scene);
std::vector<dt_geom> scene_geoms(const dt_scene& scene);

}  // namespace dt::mujoco
