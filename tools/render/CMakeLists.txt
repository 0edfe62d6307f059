# juggler-render: a logged run rendered offscreen with MuJoCo (OSMesa) to MP4 + contact sheet.
# Needs the simulator's MJCF generator (sim/model, target juggler_sim_model).
if(TARGET juggler_sim_model)
  add_library(juggler_render STATIC offscreen.cpp)
  target_include_directories(juggler_render SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(juggler_render PUBLIC mujoco::mujoco PkgConfig::OSMESA ${OpenCV_LIBS})
  add_executable(juggler-render render_main.cpp)
  target_link_libraries(juggler-render PRIVATE juggler_render juggler_sim_model juggler_lcmtypes juggler_msgs juggler_common nlohmann_json::nlohmann_json)
  target_compile_options(juggler-render PRIVATE -Wno-maybe-uninitialized)  # lcm-gen decode() inlined
endif()
