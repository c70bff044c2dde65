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
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target legqp_test_${folder})
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE legqp_test_support ${ARGN})
  legqp_target_warnings(${target})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
endfunction()

legqp_add_test_folder(core legqp_tools_io)
legqp_add_test_folder(ocp legqp_tools_io)
legqp_add_test_folder(mpc legqp_tools_io)
legqp_add_test_folder(condensing legqp_tools_io)
legqp_add_test_folder(dense legqp_tools_io)
legqp_add_test_folder(robot legqp_tools_io)
legqp_add_test_folder(wbc legqp_tools_io)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake)
endif()
