# libFuzzer harnesses for the readers of outside data: the config loader, the reference reader, the
# checkpoint reader and the Dynamixel packet parser. A project of its own, built with clang and
# -fsanitize=fuzzer,address,undefined over exactly the sources each reader needs (the main build
# stays GCC):
#   cmake -S fuzz -B build/fuzz -DCMAKE_CXX_COMPILER=clang++ && cmake --build build/fuzz -j2
#   build/fuzz/fuzz_references -max_total_time=600 build/fuzz/corpus/references   # a long run
# tests/fuzz_smoke.sh builds it and runs each harness for a few seconds (CTest fuzz/smoke).
cmake_minimum_required(VERSION 3.22)
project(dextrack_fuzz C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz harnesses need clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Eigen3 REQUIRED)
find_package(nlohmann_json REQUIRED)

set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(${SANITIZE} -fsanitize=fuzzer-no-link)
add_link_options(${SANITIZE})
include_directories(${ROOT} ${ROOT}/sdk/include)

add_library(reader_common STATIC ${ROOT}/core/common/log.cpp ${ROOT}/core/common/spelling.cpp
  ${ROOT}/core/common/atomic_file.cpp)
add_library(reader_config STATIC ${ROOT}/core/config/config.cpp)
target_link_libraries(reader_config PUBLIC reader_common yaml-cpp Eigen3::Eigen)
add_library(reader_data STATIC ${ROOT}/core/data/reference.cpp ${ROOT}/core/data/hdf5_writer.cpp
  ${ROOT}/core/data/checkpoint.cpp ${ROOT}/core/scene/object_model.cpp ${ROOT}/core/scene/mesh.cpp
  ${ROOT}/core/common/symmetry.cpp)
target_link_libraries(reader_data PUBLIC reader_common hdf5::hdf5 Eigen3::Eigen nlohmann_json::nlohmann_json)
add_library(reader_dynamixel STATIC ${ROOT}/plugins/robots/leap_dynamixel/dynamixel_protocol.cpp)

foreach(harness config references checkpoint dynamixel)
  add_executable(fuzz_${harness} fuzz_${harness}.cpp)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_config PRIVATE reader_config)
target_link_libraries(fuzz_references PRIVATE reader_data)
target_link_libraries(fuzz_checkpoint PRIVATE reader_data)
target_link_libraries(fuzz_dynamixel PRIVATE reader_dynamixel)
# The seed corpus: small valid inputs of each reader (make_seeds writes the binary ones).
add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE reader_data reader_dynamixel)
