dextrack_add_plugin(dextrack_physics_mujoco mujoco_plugin.cpp mjcf_writer.cpp mujoco_renderer.cpp)
# The renderer draws with MuJoCo on OSMesa: this plugin's one GL backend.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
target_link_libraries(dextrack_physics_mujoco PRIVATE mujoco::mujoco PkgConfig::OSMESA ${CMAKE_DL_LIBS})
