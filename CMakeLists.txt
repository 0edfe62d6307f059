cmake_minimum_required(VERSION 3.22)
project(juggler LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
option(JUGGLER_WERROR "Treat warnings as errors (CI)" OFF)
add_compile_options(-Wall -Wextra)
if(JUGGLER_WERROR)
  add_compile_options(-Werror)
endif()
# compile_commands.json in the build tree: what clang-tidy (tools/juggler lint) reads the flags from.
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Sanitizers, e.g. -DJUGGLER_SANITIZE=address,undefined (tools/juggler sanitize builds so into build-asan/).
# Frame pointers for readable reports; UBSan findings abort instead of printing and going on. Two exceptions:
# - no vptr check: GCC 12 miscompiles a call through a pointer to member function under -fsanitize=vptr (a
#   segfault, or a false "member access within misaligned address 0x1", in a 15-line program), and LCM's
#   lcm::LCM::subscribe calls every member-function handler that way;
# - no -Wmaybe-uninitialized: GCC's manual warns that the sanitizers raise false positives of it (here in
#   libstdc++'s <regex>); the build without sanitizers keeps the warning.
set(JUGGLER_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list (empty: none)")
if(JUGGLER_SANITIZE)
  add_compile_options(-fsanitize=${JUGGLER_SANITIZE} -fno-sanitize=vptr -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=${JUGGLER_SANITIZE} -fno-sanitize=vptr)
endif()

# --- dependencies: Debian 12 packages only (see README) ---------------------------------------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)
pkg_get_variable(LCM_JAR lcm-java classpath)
find_package(mujoco 2.2 REQUIRED CONFIG)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)  # juggler-view's window
find_package(orocos_kdl REQUIRED)
find_package(NLopt REQUIRED CONFIG PATHS /usr/lib/x86_64-linux-gnu/cmake/nlopt_cxx NO_DEFAULT_PATH)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio plot)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
find_package(Java COMPONENTS Development QUIET)

add_library(kdl INTERFACE)
target_include_directories(kdl SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(kdl INTERFACE ${orocos_kdl_LIBRARIES})

set(JUGGLER_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_compile_definitions(JUGGLER_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# The project's headers are included by their path from the top of the tree ("daemon/controller/plan.hpp"),
# so that two parts' headers of one name (plan.hpp, translate.hpp, faults.hpp) are never told apart by which
# folders a target happens to search.
include_directories(${PROJECT_SOURCE_DIR})

enable_testing()
add_subdirectory(msgs)
add_subdirectory(daemon)
add_subdirectory(sim)
add_subdirectory(tools)
add_subdirectory(tests)

# cmake --install: the processes and tools in PREFIX/bin and the configurations in PREFIX/share/juggler/configs,
# where an installed binary looks for them (daemon/common/config.cpp); the message schema is built into each binary.
foreach(exe juggler-sim juggler-controller juggler-planner juggler-perception juggler-run juggler-launch
            juggler-spy juggler-record juggler-logger juggler-replay juggler-replay-check juggler-replay-planner juggler-report
            juggler-plot juggler-render juggler-view juggler-inject juggler-latency juggler-feasibility juggler-feasibility-map juggler-demo
            juggler-bench-controller juggler-bench-juggling juggler-bench-perception juggler-bench-planner
            juggler-bench-sim)
  if(TARGET ${exe})
    install(TARGETS ${exe} RUNTIME DESTINATION bin)
  endif()
endforeach()
install(DIRECTORY configs/ DESTINATION share/juggler/configs)
