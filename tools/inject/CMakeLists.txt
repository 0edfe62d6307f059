# juggler-inject: malformed messages on every project channel (fault injection). garbage.* makes them (no LCM).
add_library(juggler_inject_garbage STATIC garbage.cpp)
target_link_libraries(juggler_inject_garbage PUBLIC juggler_msgs)

add_executable(juggler-inject main.cpp)
target_link_libraries(juggler-inject PRIVATE juggler_inject_garbage juggler_bus_guard PkgConfig::LCM)
