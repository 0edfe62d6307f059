# Drake wire compatibility: Drake's types (package drake, Drake's names) generated beside the project's.
file(GLOB DRAKE_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/drake/*.lcm)
set(DRAKE_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(DRAKE_HEADERS)
foreach(f ${DRAKE_LCM_FILES})
  get_filename_component(name ${f} NAME_WE)
  set(hdr ${DRAKE_GEN_DIR}/drake/${name}.hpp)
  add_custom_command(OUTPUT ${hdr}
    COMMAND ${LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${DRAKE_GEN_DIR} ${f}
    DEPENDS ${f} COMMENT "lcm-gen C++ drake.${name} (test only)" VERBATIM)
  list(APPEND DRAKE_HEADERS ${hdr})
endforeach()
add_custom_target(drake_test_msgs_gen DEPENDS ${DRAKE_HEADERS})

add_executable(test_drake_compat test_drake_compat.cpp)
add_dependencies(test_drake_compat drake_test_msgs_gen)
# GCC 12 warns falsely on lcm-gen's decode() once inlined (msg_hash is set before use).
target_compile_options(test_drake_compat PRIVATE -Wno-maybe-uninitialized)
target_include_directories(test_drake_compat SYSTEM PRIVATE ${DRAKE_GEN_DIR})
target_link_libraries(test_drake_compat PRIVATE juggler_msgs GTest::gtest_main)
add_test(NAME msgs.drake_compat COMMAND test_drake_compat)
