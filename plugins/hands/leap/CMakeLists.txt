file(READ ${CMAKE_CURRENT_SOURCE_DIR}/leap_right.urdf DEXTRACK_URDF_TEXT)
set(DEXTRACK_URDF_SYMBOL kLeapUrdf)
configure_file(${PROJECT_SOURCE_DIR}/plugins/hands/embedded_urdf.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/generated/leap_urdf.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS leap_right.urdf)
dextrack_add_plugin(dextrack_hand_leap leap_plugin.cpp)
target_include_directories(dextrack_hand_leap PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
