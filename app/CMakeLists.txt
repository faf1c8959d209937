add_executable(dextrack main.cpp)
target_link_libraries(dextrack PRIVATE dextrack_core CLI11::CLI11 nlohmann_json::nlohmann_json)
dextrack_warnings(dextrack)
install(TARGETS dextrack RUNTIME DESTINATION bin)
