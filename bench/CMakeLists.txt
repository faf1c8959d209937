# Benchmarks: never tests. Each prints a ratio against a baseline measured in the same run.
add_executable(bench_mujoco_step bench_mujoco_step.cpp)
target_link_libraries(bench_mujoco_step PRIVATE dextrack_core mujoco::mujoco TBB::tbb)
dextrack_warnings(bench_mujoco_step)
add_dependencies(bench_mujoco_step dextrack_physics_mujoco dextrack_hand_allegro)
add_executable(bench_env_step bench_env_step.cpp)
target_link_libraries(bench_env_step PRIVATE dextrack_core mujoco::mujoco TBB::tbb)
dextrack_warnings(bench_env_step)
add_dependencies(bench_env_step dextrack_physics_mujoco dextrack_hand_allegro)

# Bullet and ODE: the plugin's own source is compiled in for the raw engine loop.
add_executable(bench_ode_step bench_ode_step.cpp)
target_link_libraries(bench_ode_step PRIVATE dextrack_core PkgConfig::ODE TBB::tbb)
add_dependencies(bench_ode_step dextrack_physics_ode dextrack_hand_allegro)
add_executable(bench_bullet_step bench_bullet_step.cpp)
target_link_libraries(bench_bullet_step PRIVATE dextrack_core PkgConfig::BULLET TBB::tbb)
add_dependencies(bench_bullet_step dextrack_physics_bullet dextrack_hand_allegro)
# The plugin sources are included, not headers: their internal types trip this warning only there.
target_compile_options(bench_ode_step PRIVATE -Wno-subobject-linkage)
target_compile_options(bench_bullet_step PRIVATE -Wno-subobject-linkage)
add_executable(bench_train bench_train.cpp)
target_link_libraries(bench_train PRIVATE dextrack_core)
dextrack_warnings(bench_train)
add_dependencies(bench_train dextrack_physics_mujoco dextrack_hand_allegro dextrack_learner_ppo_il)
