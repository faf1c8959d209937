# An out-of-tree dextrack plugin: builds against an installed SDK only.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<dextrack prefix> && cmake --build build
#   DEXTRACK_PLUGIN_PATH=$PWD/build dextrack plugins
cmake_minimum_required(VERSION 3.22)
project(two_finger_hand LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(dextrack_sdk 0.1 REQUIRED)
dextrack_sdk_add_plugin(two_finger_hand two_finger_hand.cpp)
