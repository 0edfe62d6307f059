# C++ (and, when javac exists, a Java jar for lcm-spy) generated in the build tree, one command per type.
file(GLOB LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(HEADERS)
set(JAVA_SOURCES)
foreach(f ${LCM_FILES})
  get_filename_component(name ${f} NAME_WE)
  set(hdr ${GEN_DIR}/cpp/juggler/${name}.hpp)
  add_custom_command(OUTPUT ${hdr}
    COMMAND ${LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${GEN_DIR}/cpp ${f}
    DEPENDS ${f} COMMENT "lcm-gen C++ ${name}" VERBATIM)
  list(APPEND HEADERS ${hdr})
  set(jsrc ${GEN_DIR}/java/juggler/${name}.java)
  add_custom_command(OUTPUT ${jsrc}
    COMMAND ${LCM_GEN} -j --jpath ${GEN_DIR}/java ${f}
    DEPENDS ${f} COMMENT "lcm-gen Java ${name}" VERBATIM)
  list(APPEND JAVA_SOURCES ${jsrc})
endforeach()
add_custom_target(juggler_msgs_gen DEPENDS ${HEADERS})
add_library(juggler_msgs INTERFACE)
add_dependencies(juggler_msgs juggler_msgs_gen)
target_include_directories(juggler_msgs INTERFACE ${GEN_DIR}/cpp)
target_link_libraries(juggler_msgs INTERFACE PkgConfig::LCM)

if(Java_JAVAC_EXECUTABLE AND LCM_JAR)
  set(JAR ${CMAKE_CURRENT_BINARY_DIR}/juggler_msgs.jar)
  add_custom_command(OUTPUT ${JAR}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}/classes
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${GEN_DIR}/classes ${JAVA_SOURCES}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${JAR} -C ${GEN_DIR}/classes .
    DEPENDS ${JAVA_SOURCES} COMMENT "juggler_msgs.jar for lcm-spy" VERBATIM)
  add_custom_target(juggler_msgs_jar ALL DEPENDS ${JAR})
endif()

# The schema built in: the daemons and tools check messages against it, with no source tree at run time.
set(EMBEDDED ${GEN_DIR}/embedded_msgs.cpp)
add_custom_command(OUTPUT ${EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DMSGS_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${EMBEDDED} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake COMMENT "msgs schema built in" VERBATIM)
# With it, the parser of the LCM type grammar (fingerprints as lcm-gen computes them) and the length check every
# process runs on every message before a generated decoder sees it: the bus contract, below every process.
add_library(juggler_msgs_schema STATIC ${EMBEDDED} lcm_schema.cpp lcm_check.cpp)
