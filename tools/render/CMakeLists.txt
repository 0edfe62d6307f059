# juggler-render: a logged run rendered offscreen with MuJoCo (OSMesa) to MP4 + contact sheet, through the
# viewer's scene and overlays (tools/view, target juggler_view).
if(TARGET juggler_view)
  add_library(juggler_render STATIC offscreen.cpp)
  target_link_libraries(juggler_render PUBLIC PkgConfig::OSMESA)
  add_executable(juggler-render render_main.cpp)
  target_link_libraries(juggler-render PRIVATE juggler_render juggler_view juggler_common)
endif()
