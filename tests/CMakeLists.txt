find_package(Catch2 REQUIRED)
include(Catch)

# --- the C headers, compiled as C11 with every warning an error ----------------------------------
add_executable(c_headers_test c_headers/c_headers_test.c)
target_link_libraries(c_headers_test PRIVATE dextrack::sdk)
set_target_properties(c_headers_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c_headers_test PRIVATE -Wall -Wextra -pedantic -Werror)
add_test(NAME sdk/c_headers_compile_as_c11 COMMAND c_headers_test)

# --- deliberately broken plugins (and one good one), outside the real plugin directory -----------
set(DEXTRACK_FIXTURE_DIR ${CMAKE_BINARY_DIR}/test_fixtures)
foreach(fixture wrong_abi missing_function throws duplicate_a duplicate_b good_hand bad_name broken_hands)
  add_library(fixture_${fixture} MODULE fixtures/${fixture}.cpp)
  target_link_libraries(fixture_${fixture} PRIVATE dextrack::sdk)
  set_target_properties(fixture_${fixture} PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${DEXTRACK_FIXTURE_DIR})
  dextrack_warnings(fixture_${fixture})
endforeach()
file(WRITE ${DEXTRACK_FIXTURE_DIR}/libnot_a_library.so "this is a text file, not a shared library\n")
# Libraries that crash, abort or exit while loading, apart: only a child process may load them.
set(DEXTRACK_CRASH_FIXTURE_DIR ${CMAKE_BINARY_DIR}/test_fixtures_crash)
set(crash_kinds segfault abort exit static_throw)  # FIXTURE_CRASH 1 to 4
foreach(crash ${crash_kinds})
  list(FIND crash_kinds ${crash} index)
  math(EXPR code "${index} + 1")
  add_library(fixture_crash_${crash} MODULE fixtures/crash_at_load.cpp)
  target_link_libraries(fixture_crash_${crash} PRIVATE dextrack::sdk)
  target_compile_definitions(fixture_crash_${crash} PRIVATE FIXTURE_CRASH=${code})
  set_target_properties(fixture_crash_${crash} PROPERTIES PREFIX "lib" OUTPUT_NAME "crash_${crash}"
    CXX_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${DEXTRACK_CRASH_FIXTURE_DIR})
  dextrack_warnings(fixture_crash_${crash})
  list(APPEND crash_fixtures fixture_crash_${crash})
endforeach()

add_executable(unit_tests
  test_main.cpp test_plugin_host.cpp test_config.cpp test_mesh.cpp test_scene.cpp test_hands_engines.cpp
  test_sdk_helper.cpp test_tracking.cpp test_retarget.cpp test_deploy.cpp test_mining.cpp)
target_link_libraries(unit_tests PRIVATE dextrack_core Catch2::Catch2 ${urdfdom_LIBRARIES} hdf5::hdf5)
target_include_directories(unit_tests SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_compile_definitions(unit_tests PRIVATE
  DEXTRACK_FIXTURE_DIR="${DEXTRACK_FIXTURE_DIR}" DEXTRACK_CRASH_FIXTURE_DIR="${DEXTRACK_CRASH_FIXTURE_DIR}"
  DEXTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dextrack_warnings(unit_tests)
add_dependencies(unit_tests dextrack_learner_ppo_il dextrack_encoder_pointnet_ae dextrack_physics_mujoco dextrack_physics_bullet dextrack_physics_ode dextrack_hand_allegro dextrack_hand_leap
  dextrack_robot_leap_dynamixel dextrack_robot_simulated_arm dextrack_perception dextrack_generator_diffusion fixture_wrong_abi fixture_missing_function fixture_throws fixture_duplicate_a fixture_duplicate_b
  fixture_good_hand fixture_bad_name fixture_broken_hands ${crash_fixtures})
catch_discover_tests(unit_tests EXTRA_ARGS --warn NoTests)

# --- the physics conformance suite: compiled once, run against every physics plugin -------------
add_executable(physics_conformance test_main.cpp physics_conformance.cpp)
target_link_libraries(physics_conformance PRIVATE dextrack_core Catch2::Catch2)
dextrack_warnings(physics_conformance)
add_dependencies(physics_conformance dextrack_physics_mujoco dextrack_physics_bullet dextrack_physics_ode)
# One CTest entry per engine (catch_discover_tests cannot register one binary twice); the output
# lists every check, and a capability the engine lacks shows as a warning with the skipped check.
foreach(engine mujoco bullet ode)
  add_test(NAME conformance/${engine} COMMAND physics_conformance --success --reporter compact)
  set_tests_properties(conformance/${engine} PROPERTIES ENVIRONMENT "DEXTRACK_TEST_PHYSICS=dextrack.physics.${engine}")
endforeach()

# --- the command line and the installed SDK, end to end -----------------------------------------
add_test(NAME cli/commands COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:dextrack>
  ${PROJECT_SOURCE_DIR})
# The end-to-end scripts run many commands: ~3.5 min for cli/commands alone on two cores, more
# beside other tests, so they get longer than the preset's 300 s.
set_tests_properties(cli/commands PROPERTIES TIMEOUT 900)
# Training and the flywheel across two MPI ranks: the identity with one rank, a killed rank resumed.
add_test(NAME cli/ranks COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ranks_test.sh $<TARGET_FILE:dextrack> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli/ranks PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME cli/interop COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop_test.sh $<TARGET_FILE:dextrack>)
# The fuzz harnesses (fuzz/, clang + libFuzzer), a few seconds each; skipped without clang.
add_test(NAME fuzz/smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_smoke.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(fuzz/smoke PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
add_test(NAME sdk/out_of_tree_plugin COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_test.sh
  ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})

# The allocation check replaces operator new, so it gets an executable of its own.
add_executable(alloc_tests test_main.cpp test_no_allocation.cpp)
target_link_libraries(alloc_tests PRIVATE dextrack_core Catch2::Catch2)
dextrack_warnings(alloc_tests)
# Replacing new/delete with malloc/free is the point here; GCC cannot see that they pair up.
set_source_files_properties(test_no_allocation.cpp PROPERTIES COMPILE_OPTIONS -Wno-mismatched-new-delete)
add_dependencies(alloc_tests dextrack_physics_mujoco dextrack_hand_allegro)
catch_discover_tests(alloc_tests EXTRA_ARGS --warn NoTests)

# --- the learner conformance suite: the same file for every learner plugin ----------------------
add_executable(learner_conformance test_main.cpp learner_conformance.cpp)
target_link_libraries(learner_conformance PRIVATE dextrack_core Catch2::Catch2)
dextrack_warnings(learner_conformance)
add_dependencies(learner_conformance dextrack_learner_ppo_il)
foreach(learner ppo_il)
  add_test(NAME learner_conformance/${learner} COMMAND learner_conformance --success --reporter compact)
  set_tests_properties(learner_conformance/${learner} PROPERTIES ENVIRONMENT "DEXTRACK_TEST_LEARNER=dextrack.learner.${learner}")
endforeach()

# A plugin's internals are tested beside it, on its own code alone (no host).
add_executable(dynamixel_tests test_main.cpp ${PROJECT_SOURCE_DIR}/plugins/robots/leap_dynamixel/test_dynamixel.cpp)
target_link_libraries(dynamixel_tests PRIVATE dextrack_dynamixel Catch2::Catch2)
dextrack_warnings(dynamixel_tests)
catch_discover_tests(dynamixel_tests EXTRA_ARGS --warn NoTests)

# PPO's own pieces (GAE, the clipped objective, the KL-adaptive step, the imitation term), on the
# plugin's core library.
add_executable(ppo_il_tests test_main.cpp ${PROJECT_SOURCE_DIR}/plugins/learners/ppo_il/test_ppo_il.cpp)
target_link_libraries(ppo_il_tests PRIVATE dextrack_ppo_core dextrack_sdk Catch2::Catch2)
dextrack_warnings(ppo_il_tests)
catch_discover_tests(ppo_il_tests EXTRA_ARGS --warn NoTests)
add_test(NAME viewer/render_view_report COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh $<TARGET_FILE:dextrack>)

# --- the walls between the layers, from the includes and the link lines -------------------------
# --- the human-capture importers (Debian's python3: numpy, h5py) on files the test writes ----------
add_test(NAME importers/python COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/importers_test.py ${PROJECT_SOURCE_DIR})

add_test(NAME layering/walls COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.py ${PROJECT_SOURCE_DIR})
add_test(NAME layering/self_test COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.py --self-test)

# --- the hand, robot, perception, encoder and generator suites: one file, run on every plugin ---
add_executable(kind_conformance test_main.cpp kind_conformance.cpp)
target_link_libraries(kind_conformance PRIVATE dextrack_core Catch2::Catch2)
dextrack_warnings(kind_conformance)
add_dependencies(kind_conformance dextrack_hand_allegro dextrack_hand_leap dextrack_robot_leap_dynamixel
  dextrack_robot_simulated_arm dextrack_perception dextrack_encoder_pointnet_ae dextrack_generator_diffusion)
foreach(entry hand:hand.allegro hand:hand.leap robot:robot.leap_dynamixel robot:robot.simulated_arm
        perception:perception.simulated perception:perception.udp encoder:encoder.pointnet_ae
        generator:generator.diffusion)
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 kind)
  list(GET parts 1 plugin)
  add_test(NAME conformance/${plugin} COMMAND kind_conformance "[${kind}]" --success --reporter compact)
  set_tests_properties(conformance/${plugin} PROPERTIES ENVIRONMENT "DEXTRACK_TEST_PLUGIN=dextrack.${plugin}")
endforeach()
