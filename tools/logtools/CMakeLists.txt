# Log tools: record (lcm-logger + metadata), replay, report, plot. Thin mains over juggler_logtools.
add_library(juggler_logtools STATIC metadata.cpp log_summary.cpp run_data.cpp bus_recorder.cpp)
target_compile_options(juggler_logtools PRIVATE -Wno-maybe-uninitialized)  # lcm-gen decode() inlined
target_link_libraries(juggler_logtools PUBLIC juggler_lcmtypes juggler_msgs juggler_bus juggler_subprocess juggler_common)

add_executable(juggler-logger logger_main.cpp)
target_link_libraries(juggler-logger PRIVATE juggler_logtools)
add_executable(juggler-record record_main.cpp)
target_link_libraries(juggler-record PRIVATE juggler_logtools)
add_executable(juggler-replay replay_main.cpp)
target_link_libraries(juggler-replay PRIVATE juggler_logtools)
add_executable(juggler-report report_main.cpp)
target_link_libraries(juggler-report PRIVATE juggler_logtools)

add_library(juggler_plot STATIC figure.cpp)
target_link_libraries(juggler_plot PUBLIC ${OpenCV_LIBS})
target_include_directories(juggler_plot SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
add_executable(juggler-plot plot_main.cpp)
target_link_libraries(juggler-plot PRIVATE juggler_logtools juggler_plot juggler_common)
target_compile_options(juggler-plot PRIVATE -Wno-maybe-uninitialized)  # lcm-gen decode() inlined

# juggler-replay-check LOG: a log's statuses and plans through a fresh controller core; its commands against the
# logged ones.
add_executable(juggler-replay-check replay_check_main.cpp)
target_link_libraries(juggler-replay-check PRIVATE juggler_controller_node juggler_lcmtypes)

# juggler-replay-planner LOG: a run's planner inputs through a fresh planner node (memq://); its PLANs.
add_executable(juggler-replay-planner replay_planner_main.cpp)
target_link_libraries(juggler-replay-planner PRIVATE juggler_logtools juggler_planner_node nlohmann_json::nlohmann_json)
