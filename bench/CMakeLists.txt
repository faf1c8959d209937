# Benchmarks: never tests. Each prints a ratio against a baseline measured in the same run.
add_executable(bench_mujoco_step bench_mujoco_step.cpp)
target_link_libraries(bench_mujoco_step PRIVATE dextrack_core mujoco::mujoco TBB::tbb)
dextrack_warnings(bench_mujoco_step)
add_dependencies(bench_mujoco_step dextrack_physics_mujoco dextrack_hand_allegro)
add_executable(bench_env_step bench_env_step.cpp)
target_link_libraries(bench_env_step PRIVATE dextrack_core mujoco::mujoco TBB::tbb)
dextrack_warnings(bench_env_step)
add_dependencies(bench_env_step dextrack_physics_mujoco dextrack_hand_allegro)
