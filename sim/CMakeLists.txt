# The simulator: MJCF model generated from the robot description, the FRI-like engine, the juggler-sim process.
add_subdirectory(model)
# sim/cameras/ (offscreen rendering) is owned by perception; it links juggler_sim_model.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cameras/CMakeLists.txt)
  add_subdirectory(cameras)
endif()
add_subdirectory(engine)
add_subdirectory(node)
add_subdirectory(bench)
