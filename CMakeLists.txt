cmake_minimum_required(VERSION 3.23)
project(legqp VERSION 0.1.0 DESCRIPTION "Compile-time QP solvers for legged-robot MPC and WBC" LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The library: header-only, Eigen alone.
add_library(legqp INTERFACE)
add_library(legqp::legqp ALIAS legqp)
target_compile_features(legqp INTERFACE cxx_std_20)
target_link_libraries(legqp INTERFACE Eigen3::Eigen)
file(GLOB_RECURSE LEGQP_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/legqp/*.hpp)
list(FILTER LEGQP_HEADERS EXCLUDE REGEX "/include/legqp/sim/")
target_sources(legqp INTERFACE FILE_SET HEADERS BASE_DIRS include FILES ${LEGQP_HEADERS})

# The MuJoCo plant (include/legqp/sim/, Debian's libmujoco-dev): optional, only where MuJoCo is installed. Found
# directly: the packaged CMake config of MuJoCo 2.2.2 points at a missing qhull folder.
option(LEGQP_WITH_MUJOCO "Define legqp::sim and build tests/sim when MuJoCo is found" ON)
if(LEGQP_WITH_MUJOCO)
  find_library(MUJOCO_LIB mujoco)
  find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
endif()
if(LEGQP_WITH_MUJOCO AND MUJOCO_LIB AND MUJOCO_INCLUDE_DIR)
  add_library(legqp_sim INTERFACE)
  add_library(legqp::sim ALIAS legqp_sim)
  target_include_directories(legqp_sim SYSTEM INTERFACE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(legqp_sim INTERFACE legqp::legqp ${MUJOCO_LIB})
else()
  message(STATUS "legqp: MuJoCo (mujoco/mujoco.h, libmujoco) not found or LEGQP_WITH_MUJOCO=OFF: no legqp::sim target")
endif()

option(LEGQP_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(LEGQP_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(LEGQP_BUILD_TOOLS "Build the command-line tools (need nlohmann-json)" ${PROJECT_IS_TOP_LEVEL})
option(LEGQP_BUILD_BENCHMARKS "Build the benchmarks (need Google Benchmark)" OFF)
option(LEGQP_WARNINGS_AS_ERRORS "Treat warnings in our own targets as errors" ON)
# Every condensing level costs its own solver instantiations (sizes are template parameters): ON compiles every
# Np = N..0 of N = 10 and 20 into the tools, benchmarks and reference tests; OFF (scripts/test, CI) a subset.
option(LEGQP_EVERY_NP "Compile every condensing level Np into tools, benchmarks and reference tests" ON)
# With LEGQP_EVERY_NP=OFF: two levels per horizon (Np = 3 and 1 at N = 10, 7 and 1 at N = 20) instead of four, for
# scripts/bench; or one (Np = 3 at N = 10, 1 at N = 20) for the test build (scripts/test, CI), whose build is most
# of CI's 15 minutes: tools/compiled_np.hpp. For this project's own targets only.
option(LEGQP_FEW_NP "With LEGQP_EVERY_NP=OFF, compile two condensing levels per horizon instead of four" OFF)
option(LEGQP_ONE_NP "With LEGQP_EVERY_NP=OFF, compile one condensing level per horizon (overrides LEGQP_FEW_NP)" OFF)
if(LEGQP_FEW_NP)
  add_compile_definitions(LEGQP_FEW_NP=1)
endif()
if(LEGQP_ONE_NP)
  add_compile_definitions(LEGQP_ONE_NP=1)
endif()
set(LEGQP_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder with the reference data and models")

# Warnings for our own targets only; never on the INTERFACE target users link.
function(legqp_target_warnings target)
  # GCC 12's maybe-uninitialized fires on Eigen's fixed-size temporaries depending on the optimisation
  # level (false positives inside Eigen's own headers); every other warning stays an error.
  # clang: a `#pragma GCC diagnostic` naming a GCC-only warning is not an error.
  target_compile_options(${target} PRIVATE -Wall -Wextra $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>
                                           $<$<CXX_COMPILER_ID:Clang>:-Wno-unknown-warning-option>)
  if(LEGQP_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(LEGQP_BUILD_TOOLS OR LEGQP_BUILD_TESTS OR LEGQP_BUILD_BENCHMARKS)
  add_subdirectory(tools)
endif()
if(LEGQP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LEGQP_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(LEGQP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# Installation and the exported package (find_package(legqp)).
install(TARGETS legqp EXPORT legqpTargets FILE_SET HEADERS)
set(LEGQP_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/legqp)
install(EXPORT legqpTargets NAMESPACE legqp:: DESTINATION ${LEGQP_CMAKE_DIR})
configure_package_config_file(cmake/legqpConfig.cmake.in ${PROJECT_BINARY_DIR}/legqpConfig.cmake
                              INSTALL_DESTINATION ${LEGQP_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/legqpConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/legqpConfig.cmake ${PROJECT_BINARY_DIR}/legqpConfigVersion.cmake
        DESTINATION ${LEGQP_CMAKE_DIR})
