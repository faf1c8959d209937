# The object geometry encoder; like ppo_il, torch stays in one file (pointnet.cpp).
add_library(dextrack_pointnet_core STATIC pointnet.cpp)
target_link_libraries(dextrack_pointnet_core PUBLIC ${TORCH_LIBRARIES})
target_include_directories(dextrack_pointnet_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(dextrack_pointnet_core PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
dextrack_warnings(dextrack_pointnet_core)

dextrack_add_plugin(dextrack_encoder_pointnet_ae pointnet_plugin.cpp)
target_link_libraries(dextrack_encoder_pointnet_ae PRIVATE dextrack_pointnet_core)
