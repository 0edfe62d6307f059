# Faults: injected malformed messages, dropped packets, replay check. Real processes over udpm LCM.
if(TARGET juggler-sim AND TARGET juggler-controller AND TARGET juggler-inject AND TARGET juggler-replay-check)
  add_executable(test_faults_integration test_faults_integration.cpp)
  target_link_libraries(test_faults_integration PRIVATE juggler_controller_node juggler_subprocess GTest::gtest_main)
  add_dependencies(test_faults_integration juggler-sim juggler-controller juggler-inject juggler-replay-check)
  foreach(t DroppedPacketsInLockstepCostOnlyMissedCycles InjectionAtHighRateCrashesNothingAndIsCounted
            ReplayCheckPassesOnARecordedRunAndFailsOnACorruptedCommand)
    add_test(NAME faults_integration_${t} COMMAND test_faults_integration --gtest_filter=Faults.${t})
    set_tests_properties(faults_integration_${t} PROPERTIES LABELS integration TIMEOUT 90)
  endforeach()
endif()
if(TARGET juggler_inject_garbage AND TARGET juggler_sim_node)
  add_executable(test_faults_garbage test_garbage.cpp)
  target_link_libraries(test_faults_garbage PRIVATE juggler_inject_garbage juggler_sim_node juggler_controller_node juggler_bus
                        GTest::gtest_main)
  add_test(NAME faults_garbage COMMAND test_faults_garbage)
  set_tests_properties(faults_garbage PROPERTIES TIMEOUT 60)
endif()
# Fault scenarios end to end through juggler-run (configs/scenarios/fault_*.yaml), each on its own LCM group.
if(TARGET juggler-run AND TARGET juggler-sim AND TARGET juggler-controller AND TARGET juggler-planner AND TARGET juggler-inject)
  add_executable(test_fault_scenarios test_fault_scenarios.cpp)
  target_link_libraries(test_fault_scenarios PRIVATE juggler_subprocess nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(test_fault_scenarios PRIVATE JUGGLER_RUN_BIN="$<TARGET_FILE:juggler-run>"
                                                          JUGGLER_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/runs")
  add_dependencies(test_fault_scenarios juggler-run juggler-sim juggler-controller juggler-planner juggler-inject)
  foreach(t MalformedMessagesOnEveryChannelCrashNothingAndAreCounted PlannerKilledMidRunIsRestartedAndTheRunGoesOn
            StalledControllerIsBrakedAndResumesWithoutTheBacklog)
    add_test(NAME faults_scenario_${t} COMMAND test_fault_scenarios --gtest_filter=FaultScenarios.${t})
    set_tests_properties(faults_scenario_${t} PROPERTIES LABELS integration TIMEOUT 60)
  endforeach()
endif()
