# The host and the domain, one folder per room, each including only the rooms listed above it
# (tests/layering_test.py checks it). Knows no engine, hand or learner by name.
add_library(dextrack_core STATIC
  common/log.cpp common/symmetry.cpp common/atomic_file.cpp common/run_outputs.cpp common/progress.cpp common/spelling.cpp common/statistics.cpp common/build_info.cpp common/blas_kernels.cpp
  host/plugin_host.cpp
  config/config.cpp
  scene/mesh.cpp scene/object_model.cpp scene/object_catalog.cpp scene/object_points.cpp scene/object_sdf.cpp scene/scene.cpp scene/kinematics.cpp scene/scene_builder.cpp
  task/reward.cpp task/residual_action.cpp task/metrics.cpp task/grasp_offset.cpp
  data/hdf5_writer.cpp data/reference.cpp data/demonstrations.cpp data/checkpoint.cpp data/object_features.cpp data/static_floor.cpp data/tensorboard.cpp
  adapters/host_callbacks.cpp adapters/physics.cpp adapters/hand.cpp adapters/learner.cpp adapters/encoder.cpp adapters/generator.cpp adapters/perception.cpp adapters/robot.cpp
  setup/experiment.cpp setup/experiment_references.cpp setup/provenance.cpp
  references/reference_generator.cpp references/human_source.cpp references/retarget.cpp references/perturbation.cpp
  env/tracking_env.cpp env/control_step.cpp env/observation.cpp env/hand_points.cpp env/controller.cpp env/rollout.cpp env/sampling_planner.cpp env/reference_baseline.cpp
  stages/demonstration_replay.cpp stages/evaluate.cpp stages/run_dir.cpp stages/sim2sim.cpp stages/simulate.cpp stages/target_script.cpp
  learning/train.cpp learning/policy_controller.cpp learning/features.cpp learning/export.cpp
  trackers/sampling_tracker.cpp trackers/rl_tracker.cpp
  mining/mining.cpp mining/tracking_prior.cpp mining/homotopy.cpp
  flywheel/flywheel.cpp
  deploy/deploy.cpp deploy/plant.cpp
  report/report.cpp report/viewer.cpp report/page.cpp)
target_include_directories(dextrack_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dextrack_core
  PUBLIC dextrack::sdk Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp ${urdfdom_LIBRARIES} hdf5::hdf5 Ceres::ceres TBB::tbb ${CMAKE_DL_LIBS})
target_include_directories(dextrack_core SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
dextrack_warnings(dextrack_core)

# The version and the checkout's commit (--version, and every run's provenance), refreshed at every
# build; version.cmake rewrites the header only when its text changes.
add_custom_target(dextrack_version
  COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/dextrack_version.hpp -P ${CMAKE_CURRENT_SOURCE_DIR}/common/version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/dextrack_version.hpp
  COMMENT "dextrack version and commit")
add_dependencies(dextrack_core dextrack_version)
target_include_directories(dextrack_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
