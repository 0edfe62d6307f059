# The tools behind tools/juggler's verbs, one folder each.
foreach(part launch lcmtypes run spy logtools view render demo inject latency perception_bench feasibility_map)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
