# juggler-controller: the hard-real-time torque streaming daemon (docs/controller.md).
# The core knows nothing of LCM; translate.* and the process files are the edges.
add_library(juggler_controller_core STATIC
  controller.cpp controller_config.cpp control_law.cpp fault_recorder.cpp plan.cpp plan_queue.cpp safety.cpp
  stop_trajectory.cpp)
target_link_libraries(juggler_controller_core PUBLIC juggler_common)

# The process: LCM edges (translate.*), the loop (controller_node.*), real-time set-up.
add_library(juggler_controller_node STATIC translate.cpp controller_node.cpp)
target_link_libraries(juggler_controller_node PUBLIC juggler_controller_core juggler_msgs juggler_bus juggler_realtime spdlog::spdlog Threads::Threads)

add_executable(juggler-controller main.cpp)
target_link_libraries(juggler-controller PRIVATE juggler_controller_node)

add_executable(juggler-bench-controller bench_controller.cpp)
target_link_libraries(juggler-bench-controller PRIVATE juggler_controller_node benchmark::benchmark nlohmann_json::nlohmann_json)


