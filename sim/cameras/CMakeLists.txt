# Simulated depth cameras: offscreen (OSMesa) rendering of the MuJoCo model's cameras, noise, LCM packing.
add_library(juggler_sim_cameras STATIC camera_config.cpp camera_rig.cpp image_translate.cpp test_scene.cpp)
target_link_libraries(juggler_sim_cameras PUBLIC juggler_common juggler_msgs mujoco::mujoco Eigen3::Eigen
                      PRIVATE PkgConfig::OSMESA)

# The CAMERA HOOK of juggler-sim: renders and publishes CAMERA_<name> on LCM (needs the simulator's model).
if(TARGET juggler_sim_model)
  add_library(juggler_sim_camera_publisher STATIC camera_publisher.cpp)
  target_link_libraries(juggler_sim_camera_publisher PUBLIC juggler_sim_cameras juggler_sim_model Threads::Threads)
endif()
