# Installs the legqp build in LEGQP_BUILD_DIR into a fresh prefix under WORK_DIR, then configures, builds and runs
# the consumer project in CONSUMER_SOURCE_DIR against it with find_package(legqp). Run with cmake -P.
foreach(var LEGQP_BUILD_DIR CONSUMER_SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_test.cmake: ${var} is not set")
  endif()
endforeach()

if(NOT DEFINED EXAMPLES_DIR)
  get_filename_component(EXAMPLES_DIR ${CONSUMER_SOURCE_DIR}/../../examples ABSOLUTE)
endif()
set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/consumer-build)
# Start clean: a stale prefix could hide a header that is no longer installed.
file(REMOVE_RECURSE ${prefix} ${consumer_build})

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

run_step("install" ${CMAKE_COMMAND} --install ${LEGQP_BUILD_DIR} --prefix ${prefix})
if(NOT EXISTS ${prefix}/share/cmake/legqp/legqpConfig.cmake OR NOT EXISTS ${prefix}/include/legqp/legqp.hpp)
  message(FATAL_ERROR "the install tree lacks legqpConfig.cmake or legqp/legqp.hpp")
endif()

set(generator_args)
if(CMAKE_GENERATOR)
  set(generator_args -G ${CMAKE_GENERATOR})
endif()
# The consumer is built with the other compiler than the suite's when the machine has it (g++ for a clang suite,
# clang++ for a GCC one): users build with either, and the suite covers one.
set(consumer_cxx ${CXX_COMPILER})
if(CXX_COMPILER MATCHES "clang")
  find_program(other_cxx NAMES g++)
else()
  find_program(other_cxx NAMES clang++)
endif()
if(other_cxx)
  set(consumer_cxx ${other_cxx})
endif()
set(compiler_args)
if(consumer_cxx)
  set(compiler_args -DCMAKE_CXX_COMPILER=${consumer_cxx})
endif()
message(STATUS "consumer compiler: ${consumer_cxx}")
# Only the install prefix is searched for legqp: CMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY keeps a build tree out.
run_step("configure consumer" ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${consumer_build} ${generator_args}
         ${compiler_args} -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix}
         -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON -Dlegqp_DIR=${prefix}/share/cmake/legqp
         -DLEGQP_EXAMPLES_DIR=${EXAMPLES_DIR})
# Its programs are separate TUs: build them side by side (this test is the suite's longest, ctest starts it first).
cmake_host_system_information(RESULT cores QUERY NUMBER_OF_LOGICAL_CORES)
run_step("build consumer" ${CMAKE_COMMAND} --build ${consumer_build} --parallel ${cores})
file(READ ${consumer_build}/programs.txt programs)
foreach(p ${programs})
  run_step("run ${p}" ${consumer_build}/${p})
  message("${step_output}")
endforeach()
