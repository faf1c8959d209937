# Debian ships Bullet in float and double builds; the double one matches the other engines.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET GLOBAL bullet-float64)
dextrack_add_plugin(dextrack_physics_bullet bullet_plugin.cpp)
target_link_libraries(dextrack_physics_bullet PRIVATE PkgConfig::BULLET Eigen3::Eigen)
