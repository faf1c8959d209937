# The host and the domain. Knows no engine, hand or learner by name.
add_library(dextrack_core STATIC
  atomic_file.cpp config.cpp demonstrations.cpp encoder.cpp hdf5_writer.cpp evaluate.cpp experiment.cpp hand.cpp hand_points.cpp kinematics.cpp learner.cpp log.cpp mesh.cpp metrics.cpp
  object_catalog.cpp object_model.cpp human_source.cpp object_points.cpp page.cpp viewer.cpp report.cpp object_sdf.cpp perturbation.cpp physics.cpp plugin_host.cpp progress.cpp reference.cpp
  reference_generator.cpp residual_action.cpp retarget.cpp reward.cpp sampling_tracker.cpp scene.cpp sim2sim.cpp scene_builder.cpp simulate.cpp
  target_script.cpp tracking_env.cpp train.cpp robot.cpp perception.cpp deploy.cpp mining.cpp homotopy.cpp generator.cpp)
target_include_directories(dextrack_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dextrack_core
  PUBLIC dextrack::sdk Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp ${urdfdom_LIBRARIES} hdf5::hdf5 Ceres::ceres TBB::tbb ${CMAKE_DL_LIBS})
target_include_directories(dextrack_core SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
dextrack_warnings(dextrack_core)
