# Compile-fail tests of ConvexMpc: each target is left out of the default build; its ctest builds it and passes
# when the build fails with ConvexMpc's static_assert message.
foreach(case 1 2)
  set(cf_target legqp_condensing_compile_fail_${case})
  add_executable(${cf_target} EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/condensing/compile_fail/convex_mpc_wrong_solver.cpp)
  target_link_libraries(${cf_target} PRIVATE legqp::legqp)
  target_compile_definitions(${cf_target} PRIVATE LEGQP_CASE=${case})
  # The first error is the static_assert; stop there instead of instantiating the refused solver.
  target_compile_options(${cf_target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fmax-errors=1> $<$<CXX_COMPILER_ID:Clang>:-ferror-limit=1>)
  add_test(NAME condensing.convex_mpc_refuses_wrong_solver_${case}
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target ${cf_target})
endforeach()
set_tests_properties(condensing.convex_mpc_refuses_wrong_solver_1 PROPERTIES LABELS condensing
                     PASS_REGULAR_EXPRESSION "Np = 0 gives a dense QP, and this solver takes OcpQp only")
set_tests_properties(condensing.convex_mpc_refuses_wrong_solver_2 PROPERTIES LABELS condensing
                     PASS_REGULAR_EXPRESSION "Np >= 1 gives a stage-wise OcpQp, and this solver takes dense QPs only")

# The condensing tests instantiate the condensing and the solvers for every Np: -O1 keeps the 2-core build short.
file(GLOB legqp_condensing_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/condensing/*.cpp)
set_source_files_properties(${legqp_condensing_sources} PROPERTIES COMPILE_OPTIONS "-O1")

# Which condensing levels the reference checks cover: every one with LEGQP_EVERY_NP, a subset otherwise (the
# list is tools/compiled_np.hpp's, so the tests and the tools agree).
add_library(legqp_test_condensing_deps INTERFACE)
target_compile_definitions(legqp_test_condensing_deps INTERFACE LEGQP_EVERY_NP=$<BOOL:${LEGQP_EVERY_NP}>)
