add_executable(test_common test_bspline.cpp test_robot_description.cpp)
target_link_libraries(test_common PRIVATE juggler_common GTest::gtest_main)
add_test(NAME common COMMAND test_common)
