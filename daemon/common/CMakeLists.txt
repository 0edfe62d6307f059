# Pure math shared by the processes and the simulator: robot description, KDL model, config.
# Knows nothing of LCM.
add_library(juggler_common STATIC bspline.cpp config.cpp finger_motion.cpp lcm_url.cpp robot_description.cpp robot_kdl.cpp)
target_link_libraries(juggler_common PUBLIC Eigen3::Eigen yaml-cpp kdl)
# Child processes from an argv (no shell), for the tools and tests that start programs.
add_library(juggler_subprocess STATIC subprocess.cpp)
# Real-time set-up of a thread (SCHED_FIFO, mlockall, affinity): the controller's loop, the simulator's clock.
add_library(juggler_realtime STATIC realtime.cpp)
target_link_libraries(juggler_realtime PUBLIC Threads::Threads)
