add_executable(test_launch test_supervisor.cpp)
target_link_libraries(test_launch PRIVATE juggler_launch GTest::gtest_main)
add_test(NAME launch COMMAND test_launch)
set_tests_properties(launch PROPERTIES TIMEOUT 60)
