# Perception: depth images to ball states. The core knows nothing of LCM; translate.* and main.cpp do.
# The camera models alone (Eigen, no OpenCV): also used by the scoring of logs.
add_library(juggler_perception_cameras STATIC camera_model.cpp)
target_link_libraries(juggler_perception_cameras PUBLIC juggler_common Eigen3::Eigen)

add_library(juggler_perception_core STATIC
  detector.cpp frame_set.cpp perception.cpp segmentation.cpp sphere_fit.cpp tracker.cpp)
target_link_libraries(juggler_perception_core PUBLIC juggler_perception_cameras ${OpenCV_LIBS})
target_include_directories(juggler_perception_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_sources(juggler_perception_core PRIVATE gripper.cpp)

add_library(juggler_perception_translate STATIC translate.cpp)
target_link_libraries(juggler_perception_translate PUBLIC juggler_perception_core juggler_msgs)

add_executable(juggler-perception main.cpp)
target_link_libraries(juggler-perception PRIVATE juggler_perception_translate juggler_bus spdlog::spdlog)
