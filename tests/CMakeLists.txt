find_package(GTest REQUIRED)
include(GoogleTest)

# Support code shared by every test binary: the malloc interposer, paths to ../shared.
add_library(legqp_test_support STATIC support/alloc_counter.cpp)
target_include_directories(legqp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(legqp_test_support PUBLIC LEGQP_SHARED_DIR="${LEGQP_SHARED_DIR}")
target_link_libraries(legqp_test_support PUBLIC legqp::legqp GTest::gtest_main)
legqp_target_warnings(legqp_test_support)

# One test binary per folder: few binaries keep the 2-core build short.
function(legqp_add_test_folder folder)
  # A folder may add build-level tests (compile-fail, CLI runs) of its own.
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/extra.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${folder}/extra.cmake)
  endif()
  # An extra.cmake turns its folder off by setting legqp_skip_folder (sim/ without MuJoCo).
  if(legqp_skip_folder)
    return()
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  # Timing loops (*timing*.cpp) measure, they assert nothing: they build on request only
  # (target legqp_timing_<folder>), so CI spends its two cores on tests.
  set(timing_sources ${sources})
  list(FILTER timing_sources INCLUDE REGEX "timing[^/]*\\.cpp$")
  list(FILTER sources EXCLUDE REGEX "timing[^/]*\\.cpp$")
  if(timing_sources)
    add_executable(legqp_timing_${folder} EXCLUDE_FROM_ALL ${timing_sources})
    target_link_libraries(legqp_timing_${folder} PRIVATE legqp_test_support ${ARGN})
  endif()
  if(NOT sources)
    return()
  endif()
  set(target legqp_test_${folder})
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE legqp_test_support ${ARGN})
  # Extra dependencies of one folder (e.g. an XML reader) come as an INTERFACE target from its extra.cmake.
  if(TARGET legqp_test_${folder}_deps)
    target_link_libraries(${target} PRIVATE legqp_test_${folder}_deps)
  endif()
  legqp_target_warnings(${target})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
endfunction()

# Areas (one binary each, named after what it tests): core, ipm (Riccati and dense IPM), admm, mpc, condensing,
# dual_active_set (DualActiveSet and GoldfarbIdnani, the dense dual active-set solvers), prox_alm_online_active_set
# (ProxAlm and OnlineActiveSet, one binary for both), robot, wbc, tools (CLI, packaging), sim (the MuJoCo plant, the
# scenario files and the closed loop; skipped without MuJoCo), locomotion (gait, swing, footholds, reference, fall
# rule), power (RAPL and tegrastats meters, the sampler, SFPW).
foreach(area core ipm admm mpc condensing dual_active_set prox_alm_online_active_set robot wbc tools locomotion sim
        power)
  legqp_add_test_folder(${area} legqp_tools_io)
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake)
endif()
