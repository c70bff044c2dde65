# A tiny downstream project: what a user of an installed legqp writes. Built by the test
# tools.install_and_find_package against a temporary install prefix, with the compiler the suite does not use
# (see install_test.cmake), so both GCC and clang compile every solver warning-free.
cmake_minimum_required(VERSION 3.23)
project(legqp_consumer LANGUAGES CXX)

find_package(legqp 0.1 REQUIRED)

set(LEGQP_EXAMPLES_DIR "" CACHE PATH "legqp's examples/ folder: its programs are built and run too")
# Run in this order by the test driver, which stops at the first failure: legqp_consumer's "ok" line comes last.
set(programs legqp_consumer_dense_solvers legqp_consumer_ocp_solvers legqp_consumer_ocp_admm)
add_executable(legqp_consumer main.cpp)
add_executable(legqp_consumer_dense_solvers all_solvers_dense.cpp)
add_executable(legqp_consumer_ocp_solvers all_solvers_ocp.cpp)
add_executable(legqp_consumer_ocp_admm all_solvers_admm.cpp)
if(LEGQP_EXAMPLES_DIR)
  file(GLOB examples ${LEGQP_EXAMPLES_DIR}/*.cpp)
  foreach(src ${examples})
    get_filename_component(name ${src} NAME_WE)
    add_executable(legqp_example_${name} ${src})
    list(APPEND programs legqp_example_${name})
  endforeach()
endif()
list(APPEND programs legqp_consumer)
foreach(p ${programs})
  target_link_libraries(${p} PRIVATE legqp::legqp)
  # The public headers must stay warning-free in users' builds (GCC's maybe-uninitialized is off: it fires on
  # Eigen's own fixed-size temporaries, depending on the optimisation level).
  target_compile_options(${p} PRIVATE -Wall -Wextra -Werror $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
endforeach()
# The list of programs, for the test driver to run each one.
file(WRITE ${PROJECT_BINARY_DIR}/programs.txt "${programs}")
