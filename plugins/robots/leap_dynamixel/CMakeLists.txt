# The Dynamixel wire layer is a small static library: the robot plugin, the tests and the dry run's
# simulated bus all speak the same code.
find_package(Threads REQUIRED)
add_library(dextrack_dynamixel STATIC dynamixel_protocol.cpp dynamixel_bus.cpp)
target_include_directories(dextrack_dynamixel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dextrack_dynamixel PUBLIC Threads::Threads)
set_target_properties(dextrack_dynamixel PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
dextrack_warnings(dextrack_dynamixel)

dextrack_add_plugin(dextrack_robot_leap_dynamixel leap_robot_plugin.cpp)
target_link_libraries(dextrack_robot_leap_dynamixel PRIVATE dextrack_dynamixel)
