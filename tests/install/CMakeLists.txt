# An install into a temporary prefix juggles with the source tree out of reach (an empty tmpfs over it in a
# private mount namespace): nothing an installed binary needs is read from the source or the build tree.
add_test(NAME install_juggles_without_the_source_tree
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install_juggles.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(install_juggles_without_the_source_tree PROPERTIES LABELS integration TIMEOUT 300
                     SKIP_RETURN_CODE 77 RESOURCE_LOCK juggling_lockstep)
