# Pure math shared by the processes and the simulator: robot description, KDL model, config.
# Knows nothing of LCM.
add_library(juggler_common STATIC bspline.cpp config.cpp robot_description.cpp robot_kdl.cpp)
target_include_directories(juggler_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_common PUBLIC Eigen3::Eigen yaml-cpp kdl)
