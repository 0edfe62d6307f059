# juggler-planner: ballistics, trajectory optimisation (dense QP, NLopt), scheduling. The core library knows no LCM.
add_library(juggler_planner_core STATIC
  ballistics.cpp ball_gate.cpp ball_book.cpp arm.cpp qp.cpp trajopt.cpp plan.cpp planner.cpp planner_config.cpp
  feasibility.cpp pattern.cpp juggle_supervisor.cpp)
target_link_libraries(juggler_planner_core PUBLIC juggler_common NLopt::nlopt_cxx Eigen3::Eigen spdlog::spdlog)

add_executable(juggler-feasibility feasibility_main.cpp)
target_link_libraries(juggler-feasibility PRIVATE juggler_planner_core nlohmann_json::nlohmann_json)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_planner.cpp)
  add_executable(juggler-bench-planner bench_planner.cpp)
  target_link_libraries(juggler-bench-planner PRIVATE juggler_planner_core nlohmann_json::nlohmann_json)
endif()

# The process: LCM edges (translate.*), the node on the bus, the command line. A replay links the same node.
add_library(juggler_planner_node STATIC planner_node.cpp translate.cpp planner_options.cpp)
target_link_libraries(juggler_planner_node PUBLIC juggler_planner_core juggler_msgs juggler_bus spdlog::spdlog Threads::Threads)

add_executable(juggler-planner main.cpp)
target_link_libraries(juggler-planner PRIVATE juggler_planner_node)
