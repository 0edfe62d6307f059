# juggler-demo (tools/juggler demo): juggler-sim holding the arm under gravity, a ball dropped into the gripper.
add_executable(juggler-demo demo.cpp)
target_link_libraries(juggler-demo PRIVATE juggler_msgs juggler_common juggler_subprocess)
add_dependencies(juggler-demo juggler-sim)
