add_library(juggler_spy STATIC spy.cpp)
target_link_libraries(juggler_spy PUBLIC juggler_lcmtypes)
add_executable(juggler-spy main.cpp)
target_link_libraries(juggler-spy PRIVATE juggler_spy)
