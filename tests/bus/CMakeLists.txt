# The kernel channel filter and the direct datagram reader on real sockets and real LCM udpm instances.
add_executable(test_bus test_receive_filter.cpp test_datagram_receiver.cpp)
target_link_libraries(test_bus PRIVATE juggler_bus GTest::gtest_main)
add_test(NAME bus COMMAND test_bus)
