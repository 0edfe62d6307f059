# Pure math shared by the processes and the simulator: robot description, KDL model, config.
# Knows nothing of LCM.
add_library(juggler_common STATIC bspline.cpp config.cpp lcm_url.cpp robot_description.cpp robot_kdl.cpp)
target_include_directories(juggler_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_common PUBLIC Eigen3::Eigen yaml-cpp kdl)
# Child processes from an argv (no shell), for the tools and tests that start programs.
add_library(juggler_subprocess STATIC subprocess.cpp)
target_include_directories(juggler_subprocess PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
