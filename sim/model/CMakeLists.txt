# juggler_sim_model: MJCF generated from the robot description, loaded through MuJoCo's VFS. No LCM.
add_library(juggler_sim_model STATIC sim_model.cpp)
target_link_libraries(juggler_sim_model PUBLIC juggler_common mujoco::mujoco)
