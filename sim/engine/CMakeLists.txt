# juggler_sim: the simulator engine (MuJoCo world, FRI-like robot side, WSG servo, balls). No LCM.
add_library(juggler_sim STATIC engine.cpp balls.cpp fri_session.cpp iiwa_driver.cpp sim_config.cpp faults.cpp wsg_driver.cpp)
target_include_directories(juggler_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_sim PUBLIC juggler_sim_model juggler_common)
