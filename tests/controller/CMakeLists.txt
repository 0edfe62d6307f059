# Controller: unit tests of the core (safety functions, plans, control law, allocations) and integration
# tests against juggler-sim as real processes over udpm LCM.
add_executable(test_controller test_safety.cpp test_plan.cpp test_control_law.cpp test_controller_config.cpp
  test_command_gate.cpp)
target_link_libraries(test_controller PRIVATE juggler_controller_core GTest::gtest_main)
add_test(NAME controller COMMAND test_controller)

# Allocation count: its own binary, because it replaces malloc / operator new. Not in a sanitizer build, whose
# runtime replaces the allocator itself (the two would free each other's memory).
if(NOT JUGGLER_SANITIZE)
  add_executable(test_controller_alloc test_allocations.cpp)
  target_link_libraries(test_controller_alloc PRIVATE juggler_controller_node GTest::gtest)
  add_test(NAME controller_allocations COMMAND test_controller_alloc)
endif()

# Integration with the simulator (real processes, udpm LCM on a private port).
if(TARGET juggler-sim)
  add_executable(test_controller_integration test_integration.cpp)
  target_link_libraries(test_controller_integration PRIVATE juggler_controller_node GTest::gtest_main)
  add_dependencies(test_controller_integration juggler-sim juggler-controller)
  foreach(t TracksASwingNearTheSpeedLimitsWithin1mradRms StalePlanStopsSmoothlyAndHolds
            KillNineEngagesTheBrakesWithinTheCommandTimeout)
    add_test(NAME controller_integration_${t} COMMAND test_controller_integration --gtest_filter=Integration.${t})
    set_tests_properties(controller_integration_${t} PROPERTIES LABELS integration TIMEOUT 90)
  endforeach()
  add_test(NAME controller_lcm_url COMMAND test_controller_integration --gtest_filter=Url.*)
endif()

# Smoke runs of the two measurements (tiny sizes; the figures come from the full runs).
add_test(NAME controller_bench_smoke COMMAND juggler-bench-controller --ticks 2000 --json)
if(TARGET juggler-sim)
  add_test(NAME controller_latency_smoke COMMAND juggler-latency --seconds 1 --json)
  # both cyclictest runs (beside the controller, and alone) gave samples, and the interval jitter of the one beside
  set_tests_properties(controller_latency_smoke PROPERTIES LABELS integration TIMEOUT 60 PASS_REGULAR_EXPRESSION
    "\"cyclictest_alone_latency\":{[^}]*\"samples\":[1-9][0-9]*},\"cyclictest_interval_jitter\":{[^}]*\"samples\":[1-9][0-9]*},\"cyclictest_latency\":{[^}]*\"samples\":[1-9]")
endif()

# The control law against MuJoCo's inverse dynamics of the simulator's model (needs sim/model).
if(TARGET juggler_sim_model)
  add_executable(test_controller_mujoco test_control_law_mujoco.cpp)
  target_link_libraries(test_controller_mujoco PRIVATE juggler_controller_core juggler_sim_model GTest::gtest_main)
  add_test(NAME controller_mujoco COMMAND test_controller_mujoco)
endif()
