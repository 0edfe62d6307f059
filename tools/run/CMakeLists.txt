add_library(juggler_run_summary STATIC summary.cpp faults.cpp)
target_include_directories(juggler_run_summary PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_run_summary PUBLIC juggler_common juggler_msgs juggler_bus juggler_lcmtypes juggler_launch juggler_sim_clock
                      juggler_perception_score nlohmann_json::nlohmann_json)
add_executable(juggler-run main.cpp)
target_link_libraries(juggler-run PRIVATE juggler_run_summary juggler_launch)
add_executable(juggler-bench-juggling bench_juggling.cpp)
target_link_libraries(juggler-bench-juggling PRIVATE juggler_launch nlohmann_json::nlohmann_json)
