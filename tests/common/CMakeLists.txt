add_executable(test_common test_bspline.cpp test_finger_motion.cpp test_robot_description.cpp test_stats.cpp test_lcm_url.cpp
                           test_realtime.cpp)
target_link_libraries(test_common PRIVATE juggler_common juggler_realtime GTest::gtest_main)
add_test(NAME common COMMAND test_common)

# KDL against MuJoCo, both generated from the robot description.
add_executable(test_robot_model test_robot_model.cpp)
target_link_libraries(test_robot_model PRIVATE juggler_sim_model GTest::gtest_main)
add_test(NAME robot_model COMMAND test_robot_model)
