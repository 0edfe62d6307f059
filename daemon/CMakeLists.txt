# Robot-side processes and the code they share.
add_subdirectory(common)
add_subdirectory(bus)
foreach(part controller planner perception)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
