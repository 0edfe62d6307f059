# Perception measured offline: a ballistic run rendered in-process by the simulator's cameras and fed to
# perception's core (benchmark and tests). It lives with the tools because it needs the simulator's camera rig;
# the robot-side perception process never does.
add_library(juggler_perception_run STATIC ballistic_run.cpp)
target_link_libraries(juggler_perception_run PUBLIC juggler_perception_translate juggler_sim_cameras)

add_executable(juggler-bench-perception bench_perception.cpp)
target_link_libraries(juggler-bench-perception PRIVATE juggler_perception_run nlohmann_json::nlohmann_json)
