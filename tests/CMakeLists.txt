# One folder per part, mirroring the source tree. Integration tests start real processes over udpm LCM.
foreach(part common bus msgs sim controller planner perception tools view tools_launch tools_run juggling faults install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
