# The URDF is compiled into the plugin, so the library is the whole hand: nothing to install beside it.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/allegro_right.urdf DEXTRACK_URDF_TEXT)
set(DEXTRACK_URDF_SYMBOL kAllegroUrdf)
configure_file(${PROJECT_SOURCE_DIR}/plugins/hands/embedded_urdf.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/generated/allegro_urdf.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS allegro_right.urdf)
dextrack_add_plugin(dextrack_hand_allegro allegro_plugin.cpp)
target_include_directories(dextrack_hand_allegro PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
