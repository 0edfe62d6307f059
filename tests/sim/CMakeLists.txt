# Simulator tests: engine in-process (unit) and juggler-sim as a real process over udpm LCM (integration).
add_executable(test_sim_engine test_engine.cpp test_balls.cpp test_translate.cpp test_faults.cpp test_wsg_driver.cpp test_iiwa_driver.cpp
               test_wsg_driver_engine.cpp test_status_pacer.cpp)
target_link_libraries(test_sim_engine PRIVATE juggler_sim_node GTest::gtest_main)
add_test(NAME sim_engine COMMAND test_sim_engine)
set_tests_properties(sim_engine PROPERTIES TIMEOUT 120)

# Integration: juggler-sim as a real process over udpm LCM (one ctest entry per case, each well under a minute).
add_executable(test_sim_process test_sim_process.cpp)
target_link_libraries(test_sim_process PRIVATE juggler_msgs juggler_common yaml-cpp GTest::gtest_main)
target_compile_definitions(test_sim_process PRIVATE JUGGLER_SIM_EXE="$<TARGET_FILE:juggler-sim>")
add_dependencies(test_sim_process juggler-sim)
foreach(case StatusEveryPeriod StartGuardThenGravityHoldsTheArmInTorqueMode CommandTimeoutEngagesTheBrakes
        TorquesSaturateAtTheProfileLimits BallDroppedIntoTheClosedGripperStaysHeld
        LockstepRunsWithOneSeedAreIdentical MalformedCommandsAreRejectedAndCounted BadConfigFailsAtStartNamingTheKey
        LockstepWaitsForEveryParticipantAndStepsOnWithoutTheDead PauseStopsTheClock)
  add_test(NAME sim_process.${case} COMMAND test_sim_process --gtest_filter=SimProcess.${case})
  set_tests_properties(sim_process.${case} PROPERTIES LABELS integration TIMEOUT 60)
endforeach()

# Smoke runs of the bench and the demo (real processes; udpm on a port derived from the pid, so that
# concurrent runs in other build trees do not hear each other).
add_test(NAME sim_bench_smoke COMMAND juggler-bench-sim --seconds 0.2 --json)
set_tests_properties(sim_bench_smoke PROPERTIES LABELS integration TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "\"inprocess\":{\"realtime_factor\"")
add_test(NAME demo COMMAND sh -c "exec \"$0\" --lcm-url \"udpm://239.255.76.67:$((30000 + $$ % 20000))?ttl=0\""
         $<TARGET_FILE:juggler-demo>)
set_tests_properties(demo PROPERTIES LABELS integration TIMEOUT 60)
