# libtorch stays inside this plugin: ppo.cpp is the only file that includes it (it takes ~20 s
# and ~1.2 GB to compile). The core is a static library so that the tests reach its pieces.
add_library(dextrack_ppo_core STATIC ppo.cpp)
target_link_libraries(dextrack_ppo_core PUBLIC ${TORCH_LIBRARIES})
target_include_directories(dextrack_ppo_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(dextrack_ppo_core PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
dextrack_warnings(dextrack_ppo_core)

dextrack_add_plugin(dextrack_learner_ppo_il ppo_il_plugin.cpp)
target_link_libraries(dextrack_learner_ppo_il PRIVATE dextrack_ppo_core)
