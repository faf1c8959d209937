find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET GLOBAL ode)
dextrack_add_plugin(dextrack_physics_ode ode_plugin.cpp)
target_link_libraries(dextrack_physics_ode PRIVATE PkgConfig::ODE Eigen3::Eigen)
