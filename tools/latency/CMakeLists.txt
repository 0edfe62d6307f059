# juggler-latency: the controller's loop timing against juggler-sim in real time, the bus's round trip and
# cyclictest in the same run, and a figure of their distributions (docs/controller.md "Latency and jitter").
add_library(juggler_latency_figure STATIC latency_figure.cpp)
target_link_libraries(juggler_latency_figure PUBLIC juggler_plot)
add_executable(juggler-latency latency_main.cpp)
target_link_libraries(juggler-latency PRIVATE juggler_controller_node juggler_subprocess juggler_latency_figure
                      nlohmann_json::nlohmann_json)
