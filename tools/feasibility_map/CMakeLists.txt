# juggler-feasibility-map: what a cell needs (gripper closing time x arm acceleration limits -> highest apex).
add_library(juggler_feasibility_map STATIC feasibility_map.cpp)
target_link_libraries(juggler_feasibility_map PUBLIC juggler_planner_core ${OpenCV_LIBS})
target_include_directories(juggler_feasibility_map SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
add_executable(juggler-feasibility-map main.cpp)
target_link_libraries(juggler-feasibility-map PRIVATE juggler_feasibility_map nlohmann_json::nlohmann_json)
