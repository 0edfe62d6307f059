# juggler_sim_node: the LCM edge (translate.*) and the clock loop (runner.*); juggler-sim is a thin main.
add_library(juggler_sim_node STATIC translate.cpp runner.cpp status_pacer.cpp)
target_link_libraries(juggler_sim_node PUBLIC juggler_sim juggler_msgs juggler_bus juggler_realtime)

add_executable(juggler-sim main.cpp)
target_link_libraries(juggler-sim PRIVATE juggler_sim_node juggler_sim_camera_publisher)
