# Closed-loop juggling: juggler-run drives juggler-sim (lockstep) + juggler-controller + juggler-planner as real
# processes on their own udpm LCM port and the test asserts on summary.json (docs/planner.md "Closed loop").
if(TARGET juggler-run AND TARGET juggler-sim AND TARGET juggler-controller AND TARGET juggler-planner)
  add_executable(test_juggling test_juggling.cpp)
  target_link_libraries(test_juggling PRIVATE juggler_subprocess juggler_lcmtypes juggler_bus_guard nlohmann_json::nlohmann_json
                                              GTest::gtest_main)
  target_compile_definitions(test_juggling PRIVATE JUGGLER_RUN_BIN="$<TARGET_FILE:juggler-run>"
                                                   JUGGLER_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/runs")
  add_dependencies(test_juggling juggler-run juggler-sim juggler-controller juggler-planner)
  add_test(NAME juggling_one_ball COMMAND test_juggling --gtest_filter=Juggling.OneBallLockstepCatchesInARow)
  set_tests_properties(juggling_one_ball PROPERTIES LABELS integration TIMEOUT 300 RESOURCE_LOCK juggling_lockstep)
  add_test(NAME juggling_two_balls COMMAND test_juggling --gtest_filter=Juggling.TwoBallsLockstepRun)
  set_tests_properties(juggling_two_balls PROPERTIES LABELS integration TIMEOUT 300 RESOURCE_LOCK juggling_lockstep)
  add_test(NAME juggling_cell_torque_only
           COMMAND test_juggling --gtest_filter=Juggling.TorqueOnlyCellCatchesInARowAndTheRobotSideHearsNoLabChannel)
  set_tests_properties(juggling_cell_torque_only PROPERTIES LABELS integration TIMEOUT 300 RESOURCE_LOCK juggling_lockstep)
  # Perception in the loop: 50 s simulated, >= 30 catches in a row; its own udpm group (pid-derived port)
  if(TARGET juggler-perception)
    add_dependencies(test_juggling juggler-perception)
    add_test(NAME juggling_perception_one_ball
             COMMAND test_juggling --gtest_filter=Juggling.PerceptionOneBallLockstepThirtyCatchesInARow)
    set_tests_properties(juggling_perception_one_ball PROPERTIES LABELS integration TIMEOUT 400
                         RESOURCE_LOCK juggling_lockstep)
    add_test(NAME juggling_perception_two_balls
             COMMAND test_juggling --gtest_filter=Juggling.PerceptionTwoBallsLockstepTwentyCatchesInARow)
    set_tests_properties(juggling_perception_two_balls PROPERTIES LABELS integration TIMEOUT 400
                         RESOURCE_LOCK juggling_lockstep)
    # two runs of the same scenario, ground truth and perception: the same messages, byte for byte
    add_test(NAME juggling_reproducible COMMAND test_juggling --gtest_filter=Juggling.LockstepRunsRepeatMessageForMessage)
    set_tests_properties(juggling_reproducible PROPERTIES LABELS integration TIMEOUT 300 RESOURCE_LOCK juggling_lockstep)
  endif()
endif()
