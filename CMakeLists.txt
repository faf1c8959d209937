cmake_minimum_required(VERSION 3.22)
project(dextrack VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

include(GNUInstallDirs)
option(DEXTRACK_BUILD_TESTS "Build the tests" ON)
option(DEXTRACK_BUILD_BENCH "Build the benchmarks" ON)

# The build tree mirrors an install prefix, so the host finds its plugins the same way in both:
# <prefix>/bin/dextrack and <prefix>/lib/dextrack/plugins/*.so.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(DEXTRACK_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/dextrack/plugins)
# The host looks in <exe>/../lib/dextrack/plugins; keep the install layout identical.
set(CMAKE_INSTALL_LIBDIR lib)
set(DEXTRACK_PLUGIN_INSTALL_DIR lib/dextrack/plugins)

# Warnings are errors in our own code (not in third-party headers, which come in as SYSTEM).
function(dextrack_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Werror)
endfunction()

# A plugin: a MODULE library that exports only dt_plugin_negotiate and links nothing of core.
function(dextrack_add_plugin target)
  add_library(${target} MODULE ${ARGN})
  target_link_libraries(${target} PRIVATE dextrack::sdk)
  set_target_properties(${target} PROPERTIES
    PREFIX "lib" CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${DEXTRACK_PLUGIN_OUTPUT_DIR})
  target_link_options(${target} PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
  dextrack_warnings(${target})
  install(TARGETS ${target} LIBRARY DESTINATION ${DEXTRACK_PLUGIN_INSTALL_DIR})
endfunction()

# A hand plugin compiles its URDF into the library: the plugin file is the whole hand.
# dextrack_embed_urdf(<target> <urdf file> <C++ symbol>) makes "<symbol>.hpp" includable.
function(dextrack_embed_urdf target urdf symbol)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${urdf} DEXTRACK_URDF_TEXT)
  set(DEXTRACK_URDF_SYMBOL ${symbol})
  configure_file(${PROJECT_SOURCE_DIR}/plugins/hands/embedded_urdf.hpp.in
    ${CMAKE_CURRENT_BINARY_DIR}/generated/${symbol}.hpp @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${urdf})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
endfunction()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(mujoco REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Ceres REQUIRED)
# Debian's Ceres config (and the FindBLAS it runs for SuiteSparse) links ATLAS's BLAS, libf77blas
# and libatlas, by name where libatlas-base-dev is installed. In an executable's NEEDED list they
# come before OpenBLAS, so ATLAS would serve sgemm_ to every plugin that calls BLAS, libtorch in
# the learners included (README, "The learner's BLAS"). Linked by SONAME instead (libblas.so.3,
# liblapack.so.3), the system's BLAS alternative serves them: OpenBLAS, as the learners expect.
foreach(_target Ceres::ceres BLAS::BLAS LAPACK::LAPACK SuiteSparse::Config)
  if(TARGET ${_target})
    get_target_property(_links ${_target} INTERFACE_LINK_LIBRARIES)
    if(_links)
      list(FILTER _links EXCLUDE REGEX "libf77blas|libatlas")
      set_target_properties(${_target} PROPERTIES INTERFACE_LINK_LIBRARIES "${_links}")
    endif()
  endif()
endforeach()
find_package(Torch REQUIRED)  # only the learner plugins link it

add_subdirectory(sdk)
add_subdirectory(core)
add_subdirectory(app)
add_subdirectory(viewer)
add_subdirectory(plugins/physics/mujoco)
add_subdirectory(plugins/physics/ode)
add_subdirectory(plugins/physics/bullet)
add_subdirectory(plugins/hands/allegro)
add_subdirectory(plugins/hands/leap)
add_subdirectory(plugins/learners/ppo_il)
add_subdirectory(plugins/learners/pointnet_ae)
add_subdirectory(plugins/learners/diffusion)
add_subdirectory(plugins/robots/leap_dynamixel)
add_subdirectory(plugins/robots/simulated_arm)
add_subdirectory(plugins/perception)
if(DEXTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEXTRACK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
