add_executable(test_sim_cameras test_camera_rig.cpp)
target_link_libraries(test_sim_cameras PRIVATE juggler_sim_cameras GTest::gtest_main)
add_test(NAME sim_cameras COMMAND test_sim_cameras)
set_tests_properties(sim_cameras PROPERTIES TIMEOUT 60)

add_executable(test_perception test_sphere_fit.cpp test_tracker.cpp test_gripper.cpp)
target_link_libraries(test_perception PRIVATE juggler_perception_core GTest::gtest_main)
add_test(NAME perception COMMAND test_perception)
set_tests_properties(perception PROPERTIES TIMEOUT 60)

add_executable(test_perception_render test_perception_render.cpp)
target_link_libraries(test_perception_render PRIVATE juggler_perception_run GTest::gtest_main)
add_test(NAME perception_render COMMAND test_perception_render)
set_tests_properties(perception_render PROPERTIES TIMEOUT 120)

add_executable(test_perception_process test_perception_process.cpp)
target_link_libraries(test_perception_process PRIVATE juggler_perception_run juggler_perception_score juggler_subprocess yaml-cpp GTest::gtest)
if(TARGET juggler-sim)
  set(JUGGLER_SIM_BIN $<TARGET_FILE:juggler-sim>)
  add_dependencies(test_perception_process juggler-sim juggler-perception)
else()
  set(JUGGLER_SIM_BIN "")
endif()
target_compile_definitions(test_perception_process PRIVATE JUGGLER_SIM_EXE="${JUGGLER_SIM_BIN}"
                                                           JUGGLER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# One ctest entry per case (each well under a minute).
foreach(case CarriesOnThroughBadInputAndAStoppedCamera ClosedLoopWithoutNoise ClosedLoopWithDefaultNoise)
  add_test(NAME perception_process.${case}
           COMMAND test_perception_process --gtest_filter=PerceptionProcess.${case} $<TARGET_FILE:juggler-perception>
                   ${JUGGLER_SIM_BIN})
  set_tests_properties(perception_process.${case} PROPERTIES LABELS integration TIMEOUT 60)
endforeach()

# Smoke test of the benchmark at a tiny size (the figures come from `tools/juggler bench perception`).
add_test(NAME perception_bench_smoke
         COMMAND juggler-bench-perception --volleys 1 --render-frames 3 --json)
set_tests_properties(perception_bench_smoke PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "\"position_rms_mm\"")
