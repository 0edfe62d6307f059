# juggler-view: the live MuJoCo window (GLFW). Its pure parts (messages to the shown state, overlay geometry,
# log playback) and the MuJoCo scene are a library that juggler-render shares.
if(TARGET juggler_sim_model)
  add_library(juggler_view STATIC view_state.cpp overlays.cpp log_player.cpp scene.cpp camera_panel.cpp controls.cpp)
  target_link_libraries(juggler_view PUBLIC juggler_sim_model juggler_controller_node juggler_planner_node
                                            juggler_perception_translate juggler_lcmtypes juggler_bus
                                            mujoco::mujoco nlohmann_json::nlohmann_json ${OpenCV_LIBS})
  target_include_directories(juggler_view SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  target_compile_options(juggler_view PRIVATE -Wno-maybe-uninitialized)  # lcm-gen decode() inlined

  add_executable(juggler-view view_main.cpp)
  target_link_libraries(juggler-view PRIVATE juggler_view PkgConfig::GLFW3)
endif()
