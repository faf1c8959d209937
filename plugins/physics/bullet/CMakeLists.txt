# Debian ships Bullet in float and double builds; the double one matches the other engines.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET GLOBAL bullet-float64)
# The engine code, a static library: the plugin's C ABI and the stepping benchmark's raw loop share it.
add_library(dextrack_physics_bullet_engine STATIC bullet_world.cpp)
target_include_directories(dextrack_physics_bullet_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dextrack_physics_bullet_engine PUBLIC dextrack::sdk PkgConfig::BULLET Eigen3::Eigen)
set_target_properties(dextrack_physics_bullet_engine PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
dextrack_warnings(dextrack_physics_bullet_engine)
dextrack_add_plugin(dextrack_physics_bullet bullet_plugin.cpp)
target_link_libraries(dextrack_physics_bullet PRIVATE dextrack_physics_bullet_engine)
