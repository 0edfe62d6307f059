# The viewer (tools/view): its pure parts and its MuJoCo scene (no GL needed), then juggler-view itself under
# Xvfb, its screenshots checked pixel by pixel against where the log puts the arm and a ball.
if(TARGET juggler_view)
  add_executable(test_view test_view_state.cpp test_scene.cpp test_camera_panel.cpp)
  target_compile_options(test_view PRIVATE -Wno-maybe-uninitialized)  # lcm-gen decode() inlined
  target_link_libraries(test_view PRIVATE juggler_view GTest::gtest_main)
  add_test(NAME view COMMAND test_view)
  set_tests_properties(view PROPERTIES TIMEOUT 120)
endif()

if(TARGET juggler-view)
  add_executable(test_view_window test_view_window.cpp)
  target_compile_options(test_view_window PRIVATE -Wno-maybe-uninitialized)
  target_compile_definitions(test_view_window PRIVATE JUGGLER_VIEW_EXE="$<TARGET_FILE:juggler-view>")
  target_link_libraries(test_view_window PRIVATE juggler_view juggler_subprocess GTest::gtest_main)
  add_dependencies(test_view_window juggler-view)
  add_test(NAME view_window COMMAND test_view_window)
  set_tests_properties(view_window PROPERTIES LABELS integration TIMEOUT 300)
endif()
