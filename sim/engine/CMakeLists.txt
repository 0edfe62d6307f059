# juggler_sim: the simulator engine (MuJoCo world, FRI-like robot side, WSG servo, balls). No LCM.
add_library(juggler_sim STATIC engine.cpp balls.cpp fri_session.cpp iiwa_driver.cpp sim_config.cpp faults.cpp wsg_driver.cpp)
target_link_libraries(juggler_sim PUBLIC juggler_sim_model juggler_common)
