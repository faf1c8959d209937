# The SDK: C headers (the ABI) and a header-only C++ helper. Installed with a CMake package so
# an out-of-tree plugin builds with find_package(dextrack_sdk).
add_library(dextrack_sdk INTERFACE)
add_library(dextrack::sdk ALIAS dextrack_sdk)
target_include_directories(dextrack_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(dextrack_sdk INTERFACE cxx_std_17)
set_target_properties(dextrack_sdk PROPERTIES EXPORT_NAME sdk)

include(CMakePackageConfigHelpers)
install(DIRECTORY include/dextrack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS dextrack_sdk EXPORT dextrack_sdkTargets)
install(EXPORT dextrack_sdkTargets NAMESPACE dextrack:: DESTINATION lib/cmake/dextrack_sdk)
configure_package_config_file(cmake/dextrack_sdkConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/dextrack_sdkConfig.cmake INSTALL_DESTINATION lib/cmake/dextrack_sdk)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dextrack_sdkConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dextrack_sdkConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/dextrack_sdkConfigVersion.cmake
  cmake/DextrackPlugin.cmake DESTINATION lib/cmake/dextrack_sdk)
