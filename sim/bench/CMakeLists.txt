# juggler-bench-sim (tools/juggler bench sim): lockstep real-time factor and the status/command round trip.
add_executable(juggler-bench-sim bench_sim.cpp)
target_link_libraries(juggler-bench-sim PRIVATE juggler_sim_node juggler_subprocess nlohmann_json::nlohmann_json)
