# juggler-planner: ballistics, trajectory optimisation (dense QP, NLopt), scheduling. The core library knows no LCM.
add_library(juggler_planner_core STATIC
  ballistics.cpp ball_gate.cpp arm.cpp qp.cpp trajopt.cpp plan.cpp planner.cpp planner_config.cpp feasibility.cpp)
target_include_directories(juggler_planner_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_planner_core PUBLIC juggler_common NLopt::nlopt_cxx Eigen3::Eigen)

add_executable(juggler-feasibility feasibility_main.cpp)
target_link_libraries(juggler-feasibility PRIVATE juggler_planner_core nlohmann_json::nlohmann_json)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_planner.cpp)
  add_executable(juggler-bench-planner bench_planner.cpp)
  target_link_libraries(juggler-bench-planner PRIVATE juggler_planner_core nlohmann_json::nlohmann_json)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(juggler-planner main.cpp planner_node.cpp translate.cpp)
  target_link_libraries(juggler-planner PRIVATE juggler_planner_core juggler_msgs juggler_bus spdlog::spdlog Threads::Threads)
endif()
