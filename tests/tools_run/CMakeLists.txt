# juggler-run's safety: no shell, no orphans, one bus per run. Unit parts first, then the real process graph.
add_executable(test_subprocess_bus_guard test_subprocess_bus_guard.cpp)
target_link_libraries(test_subprocess_bus_guard PRIVATE juggler_subprocess juggler_bus_guard GTest::gtest_main)
add_test(NAME run_subprocess_bus_guard COMMAND test_subprocess_bus_guard)
set_tests_properties(run_subprocess_bus_guard PROPERTIES TIMEOUT 60)
if(TARGET juggler-run AND TARGET juggler-sim AND TARGET juggler-controller AND TARGET juggler-planner AND TARGET juggler-inject)
  add_executable(test_run_safety test_run_safety.cpp)
  target_link_libraries(test_run_safety PRIVATE juggler_bus_guard juggler_subprocess nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(test_run_safety PRIVATE JUGGLER_RUN_BIN="$<TARGET_FILE:juggler-run>"
                             JUGGLER_INJECT_BIN="$<TARGET_FILE:juggler-inject>"
                             JUGGLER_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/runs")
  add_dependencies(test_run_safety juggler-run juggler-sim juggler-controller juggler-planner juggler-inject juggler-plot)
  foreach(t ShellTextInAScenarioNameOrTheOutputFolderRunsNothing KillKillOfTheRunLeavesNoChildAliveAfterOneSecond
            HangupStopsTheRunLikeCtrlC ARunRefusesABusThatIsInUse TwoRunsSideBySideWithNoUrlEachJuggleOnTheirOwnBus
            TwoHostsOverAVethLinkJuggle)
    add_test(NAME run_safety_${t} COMMAND test_run_safety --gtest_filter=RunSafety.${t})
    set_tests_properties(run_safety_${t} PROPERTIES LABELS integration TIMEOUT 300 RESOURCE_LOCK juggling_lockstep)
  endforeach()
endif()
if(TARGET juggler-run AND TARGET juggler-replay-planner)
  add_executable(test_run_replay test_run_replay.cpp)
  target_link_libraries(test_run_replay PRIVATE juggler_subprocess GTest::gtest_main)
  target_compile_definitions(test_run_replay PRIVATE JUGGLER_RUN_BIN="$<TARGET_FILE:juggler-run>"
                             JUGGLER_REPLAY_PLANNER_BIN="$<TARGET_FILE:juggler-replay-planner>"
                             JUGGLER_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/runs")
  add_dependencies(test_run_replay juggler-run juggler-sim juggler-controller juggler-planner juggler-replay-planner)
  add_test(NAME run_replay_planner COMMAND test_run_replay)
  set_tests_properties(run_replay_planner PROPERTIES LABELS integration TIMEOUT 300 RESOURCE_LOCK juggling_lockstep)
endif()
