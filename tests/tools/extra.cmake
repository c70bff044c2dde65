# Build-level tests of the tools area: header self-containment, install + find_package, the legqp-solve CLI.
# Included from legqp_add_test_folder(tools ...) in tests/CMakeLists.txt (function scope).

# The GoogleTest binary of this folder (legqp_test_tools) finds its malformed-input files here.
add_library(legqp_test_tools_deps INTERFACE)
target_compile_definitions(legqp_test_tools_deps INTERFACE LEGQP_TOOLS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/tools/data")
# The condensed runs of the registry are tested with the real solvers (test_registry_condensing.cpp): the
# registry library is built for the CLI anyway.
if(TARGET legqp_solver_registry)
  target_link_libraries(legqp_test_tools_deps INTERFACE legqp_solver_registry)
endif()

# --- Every public header compiles on its own -------------------------------------------------------
# One generated TU per header, holding only `#include <legqp/...>`; an OBJECT library so nothing links.
# sim/ needs MuJoCo and has its own target, so it is left out like in the installed header set.
file(GLOB_RECURSE legqp_public_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
     ${PROJECT_SOURCE_DIR}/include/legqp/*.hpp)
list(FILTER legqp_public_headers EXCLUDE REGEX "^legqp/sim/")
set(self_contained_sources)
foreach(header ${legqp_public_headers})
  string(REGEX REPLACE "[/.]" "_" stem ${header})
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/header_self_contained/${stem}.cpp)
  # file(CONFIGURE) rewrites only on change, so a reconfigure does not rebuild every TU.
  file(CONFIGURE OUTPUT ${tu} CONTENT "// Generated: checks that <${header}> compiles alone.\n#include <${header}>\n")
  list(APPEND self_contained_sources ${tu})
endforeach()
if(self_contained_sources)
  add_library(legqp_header_self_contained OBJECT ${self_contained_sources})
  target_link_libraries(legqp_header_self_contained PRIVATE legqp::legqp)
  # Parsing Eigen/Core is most of each of these ~50 TUs; every legqp header includes it (core/storage.hpp), so a
  # precompiled Eigen/Core checks the same thing, at half the CPU.
  target_precompile_headers(legqp_header_self_contained PRIVATE <Eigen/Core>)
  legqp_target_warnings(legqp_header_self_contained)
  # A ctest entry too, so `ctest -R header` says the check exists (the build itself is the check).
  add_test(NAME tools.header_self_contained
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target legqp_header_self_contained)
  set_tests_properties(tools.header_self_contained PROPERTIES LABELS tools RUN_SERIAL TRUE)
endif()

# --- Install into a temporary prefix and build a consumer with find_package --------------------------
add_test(NAME tools.install_and_find_package
         COMMAND ${CMAKE_COMMAND}
                 -DLEGQP_BUILD_DIR=${PROJECT_BINARY_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/packaging
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/packaging_test
                 -DCMAKE_GENERATOR=${CMAKE_GENERATOR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/install_test.cmake)
# COST: the longest test (it compiles a consumer): a parallel ctest starts it first, beside the others.
set_tests_properties(tools.install_and_find_package PROPERTIES LABELS tools TIMEOUT 300 COST 1000
                     PASS_REGULAR_EXPRESSION "legqp consumer: ok")

# --- legqp-solve ------------------------------------------------------------------------------------
if(TARGET legqp-solve)
  set(ocp_dir ${LEGQP_SHARED_DIR}/data/ocp)
  set(cli $<TARGET_FILE:legqp-solve>)
  foreach(n 10 20)
    foreach(mode speed_abs speed balance robust)
      add_test(NAME tools.cli.N${n}.${mode} COMMAND ${cli} --ocp ${ocp_dir}/qp_N${n}.json --solver ipm:${mode})
      # speed_abs and speed stop at HPIPM's 15-iteration default on these problems (see data/ocp/README.md),
      # so only the converging modes must say solved; every mode must print the one JSON line.
      if(mode STREQUAL "balance" OR mode STREQUAL "robust")
        set(expect "\"status\":\"solved\"")
      else()
        set(expect "\"status\":\"[a-z_]+\",\"iterations\":[0-9]+")
      endif()
      set_tests_properties(tools.cli.N${n}.${mode} PROPERTIES LABELS tools PASS_REGULAR_EXPRESSION "${expect}")
    endforeach()
    add_test(NAME tools.cli.N${n}.warm
             COMMAND ${cli} --ocp ${ocp_dir}/qp_N${n}.json --solver ipm:balance --warm --repeat 5)
    set_tests_properties(tools.cli.N${n}.warm PROPERTIES LABELS tools
                         PASS_REGULAR_EXPRESSION "\"status\":\"solved\".*\"warm\":true")
  endforeach()
  # A hard warm start (the gradient perturbed by 100 %) that ends unsolved must still report a status: the
  # infeasibility check once took maxCoeff() of the terminal stage's empty multipliers (an assertion here).
  add_test(NAME tools.cli.N10.warm_perturbed_unsolved
           COMMAND ${cli} --ocp ${ocp_dir}/qp_N10.json --solver ipm:balance --warm --warm-perturb 1)
  set_tests_properties(tools.cli.N10.warm_perturbed_unsolved PROPERTIES LABELS tools
                       PASS_REGULAR_EXPRESSION "\"status\":\"[a-z_]+\",\"iterations\":[0-9]+")
  # ADMM (OSQP-class) stops at its loose default tolerance; with --polish it is asked for the polished point.
  add_test(NAME tools.cli.N10.admm COMMAND ${cli} --ocp ${ocp_dir}/qp_N10.json --solver admm)
  add_test(NAME tools.cli.N10.admm_polish COMMAND ${cli} --ocp ${ocp_dir}/qp_N10.json --solver admm --polish --tol 1e-6)
  set_tests_properties(tools.cli.N10.admm tools.cli.N10.admm_polish PROPERTIES LABELS tools
                       PASS_REGULAR_EXPRESSION "\"solver\":\"admm\",\"status\":\"[a-z_]+\",\"iterations\":[0-9]+")

  # Dense solvers on the condensed MPC files and a Maros-Meszaros problem.
  set(dense_dir ${LEGQP_SHARED_DIR}/data/dense)
  foreach(solver dual-active-set goldfarb-idnani online-active-set online-active-set:mpc prox-alm)
    foreach(file ${dense_dir}/QUADMPC_N10.txt ${LEGQP_SHARED_DIR}/data/maros/HS21.txt)
      get_filename_component(stem ${file} NAME_WE)
      add_test(NAME tools.cli.${solver}.${stem} COMMAND ${cli} --dense ${file} --solver ${solver})
      set_tests_properties(tools.cli.${solver}.${stem} PROPERTIES LABELS tools PASS_REGULAR_EXPRESSION "\"status\":\"solved\"")
    endforeach()
  endforeach()

  # Condensing (--np): partial with an OCP solver, full with a dense solver and with admm (DenseAdmm); the
  # reported point is the expanded one, judged on the original problem. Objective agreement with the sparse solve
  # at every compiled level is checked in test_solver_registry.cpp (ToolsCondensing.*).
  # The levels compiled in (tools/compiled_np.hpp): the test build's one per horizon, else 3, 1 and 7, 1 at least.
  if(NOT LEGQP_EVERY_NP AND LEGQP_ONE_NP)
    set(levels_10 3)
    set(levels_20 1)
  else()
    set(levels_10 3 1)
    set(levels_20 7 1)
  endif()
  foreach(n 10 20)
    list(GET levels_${n} 0 first)
    foreach(np ${levels_${n}})
      add_test(NAME tools.cli.N${n}.np${np}.balance COMMAND ${cli} --ocp ${ocp_dir}/qp_N${n}.json --solver ipm:balance --np ${np})
      set_tests_properties(tools.cli.N${n}.np${np}.balance PROPERTIES LABELS tools
                           PASS_REGULAR_EXPRESSION "\"status\":\"solved\".*\"np\":${np},\"condense_us\":[0-9.e+-]+,\"qp_solve_us\":[0-9.e+-]+,\"expand_us\":[0-9.e+-]+,\"N\":${n}")
    endforeach()
    add_test(NAME tools.cli.N${n}.np${first}.warm COMMAND ${cli} --ocp ${ocp_dir}/qp_N${n}.json --solver ipm:balance --np ${first} --warm --repeat 3)
    set_tests_properties(tools.cli.N${n}.np${first}.warm PROPERTIES LABELS tools
                         PASS_REGULAR_EXPRESSION "\"status\":\"solved\".*\"np\":${first}.*\"warm\":true.*\"warm_start_from\":\"solved\"")
    foreach(solver dense-ipm:balance dual-active-set admm)
      set(extra "")
      if(solver STREQUAL "admm")
        set(extra --polish --tol 1e-6)  # at OSQP's 1e-3 the contract says solved_inaccurate (the test below)
      endif()
      add_test(NAME tools.cli.N${n}.np0.${solver} COMMAND ${cli} --ocp ${ocp_dir}/qp_N${n}.json --solver ${solver} --np 0 ${extra})
      set_tests_properties(tools.cli.N${n}.np0.${solver} PROPERTIES LABELS tools
                           PASS_REGULAR_EXPRESSION "\"solver\":\"${solver}\",\"status\":\"solved\".*\"np\":0,")
    endforeach()
  endforeach()
  add_test(NAME tools.cli.N10.np3.admm COMMAND ${cli} --ocp ${ocp_dir}/qp_N10.json --solver admm --np 3 --polish --tol 1e-6)
  set_tests_properties(tools.cli.N10.np3.admm PROPERTIES LABELS tools
                       PASS_REGULAR_EXPRESSION "\"solver\":\"admm\",\"status\":\"solved\".*\"np\":3,")
  # Large blocks (one block of 120 inputs at N = 10, of 240 inputs and 320 rows at N = 20): OcpAdmm's heap workspace.
  if(1 IN_LIST levels_10)
    add_test(NAME tools.cli.N10.np1.admm COMMAND ${cli} --ocp ${ocp_dir}/qp_N10.json --solver admm --np 1 --polish --tol 1e-6)
    set_tests_properties(tools.cli.N10.np1.admm PROPERTIES LABELS tools
                         PASS_REGULAR_EXPRESSION "\"solver\":\"admm\",\"status\":\"solved\".*\"np\":1,")
  endif()
  # The status contract in the CLI: OSQP's own test passes at its 1e-3 tolerances, the KKT residual of the original
  # problem (2e-5) is above the contract's 1e-6.
  add_test(NAME tools.cli.N10.np0.admm_defaults COMMAND ${cli} --ocp ${ocp_dir}/qp_N10.json --solver admm --np 0)
  set_tests_properties(tools.cli.N10.np0.admm_defaults PROPERTIES LABELS tools
                       PASS_REGULAR_EXPRESSION "\"solver\":\"admm\",\"status\":\"solved_inaccurate\".*\"np\":0,")
  add_test(NAME tools.cli.N20.np1.admm COMMAND ${cli} --ocp ${ocp_dir}/qp_N20.json --solver admm --np 1 --polish --tol 1e-6)
  set_tests_properties(tools.cli.N20.np1.admm PROPERTIES LABELS tools
                       PASS_REGULAR_EXPRESSION "\"solver\":\"admm\",\"status\":\"solved\".*\"np\":1,")
  foreach(solver dense-ipm:balance admm)
    set(extra "")
    if(solver STREQUAL "admm")
      set(extra --polish --tol 1e-6)
    endif()
    add_test(NAME tools.cli.${solver}.QUADMPC_N10 COMMAND ${cli} --dense ${LEGQP_SHARED_DIR}/data/dense/QUADMPC_N10.txt --solver ${solver} ${extra})
    set_tests_properties(tools.cli.${solver}.QUADMPC_N10 PROPERTIES LABELS tools PASS_REGULAR_EXPRESSION "\"status\":\"solved\"")
  endforeach()

  # Errors: a non-zero exit, nothing on stdout, and a message on stderr that names the problem.
  set(bad_dir ${CMAKE_CURRENT_SOURCE_DIR}/tools/data)
  set(n10 ${ocp_dir}/qp_N10.json)
  # A level left out of the CI subset (LEGQP_EVERY_NP=OFF) is refused with the option's name.
  set(np_case "")
  if(NOT LEGQP_EVERY_NP)
    set(np_case "np_not_compiled|configure with -DLEGQP_EVERY_NP=ON|--ocp;${n10};--solver;ipm:balance;--np;5")
  endif()
  foreach(case
      "malformed_json|not valid JSON|--ocp;${bad_dir}/malformed.json;--solver;ipm:speed"
      "wrong_horizon|horizon N = 7 is not compiled in|--ocp;${bad_dir}/horizon7.json;--solver;ipm:speed"
      "wrong_sizes|'nu' is not 12|--ocp;${bad_dir}/n10_wrong_nu.json;--solver;ipm:speed"
      "missing_file|cannot open|--ocp;${bad_dir}/does_not_exist.json;--solver;ipm:speed"
      "unknown_solver|unknown solver 'ipm:fastest'|--ocp;${n10};--solver;ipm:fastest"
      "unknown_option|unknown option '--frobnicate'|--ocp;${n10};--solver;ipm:speed;--frobnicate"
      "bad_number|--repeat|--ocp;${n10};--solver;ipm:speed;--repeat;many"
      "no_problem|--ocp or --dense|--solver;ipm:speed"
      "ocp_solver_on_dense|takes OCP problems|--dense;${LEGQP_SHARED_DIR}/data/dense/QUADMPC_N10.txt;--solver;ipm:speed"
      "dense_solver_on_ocp|takes dense problems|--ocp;${n10};--solver;dual-active-set"
      "np_too_large|at most N = 10|--ocp;${n10};--solver;ipm:speed;--np;11"
      "polish_unsupported|no polishing step|--ocp;${n10};--solver;ipm:speed;--polish"
      "ocp_solver_np0|takes stage-wise OCP problems|--ocp;${n10};--solver;ipm:balance;--np;0"
      "dense_solver_np3|--np 3 keeps a stage-wise OCP QP|--ocp;${n10};--solver;dual-active-set;--np;3"
      "dense_ipm_on_ocp|takes dense problems|--ocp;${n10};--solver;dense-ipm:balance"
      "nu_overflow|'nu' is not 12|--ocp;${bad_dir}/n10_nu_overflow.json;--solver;ipm:speed"
      "N_overflow|field 'N' disagrees|--ocp;${bad_dir}/n10_N_overflow.json;--solver;ipm:speed"
      "absurd_repeat|--repeat expects at most 1000000|--ocp;${n10};--solver;ipm:speed;--repeat;2147483647"
      "dense_huge_n|implausible sizes|--dense;${bad_dir}/dense_huge_n.txt;--solver;dual-active-set"
      "dense_fractional_n|implausible sizes|--dense;${bad_dir}/dense_fractional_n.txt;--solver;dual-active-set"
      "dense_trailing|unexpected content after 'end'|--dense;${bad_dir}/dense_trailing.txt;--solver;dual-active-set"
      "${np_case}")
    if(case STREQUAL "")
      continue()
    endif()
    string(REPLACE "|" ";" fields "${case}")
    list(POP_FRONT fields name expect)
    string(REPLACE ";" "|" args "${fields}")
    add_test(NAME tools.cli.error.${name}
             COMMAND ${CMAKE_COMMAND} "-DEXE=${cli}" "-DARGS=${args}" "-DEXPECT=${expect}"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/expect_failure.cmake)
    set_tests_properties(tools.cli.error.${name} PROPERTIES LABELS tools)
  endforeach()
endif()

# --- The README's first program compiles and runs ---------------------------------------------------
file(READ ${PROJECT_SOURCE_DIR}/README.md readme)
string(FIND "${readme}" "```cpp\n" begin)
if(begin EQUAL -1)
  message(FATAL_ERROR "README.md has no ```cpp block for tools.readme_snippet")
endif()
math(EXPR begin "${begin} + 7")
string(SUBSTRING "${readme}" ${begin} -1 rest)
string(FIND "${rest}" "```" end)
string(SUBSTRING "${rest}" 0 ${end} snippet)
set(snippet_file ${CMAKE_CURRENT_BINARY_DIR}/readme_snippet.cpp)
file(CONFIGURE OUTPUT ${snippet_file} CONTENT "// Generated from README.md\n${snippet}" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/README.md)
add_executable(legqp_readme_snippet ${snippet_file})
target_link_libraries(legqp_readme_snippet PRIVATE legqp::legqp)
legqp_target_warnings(legqp_readme_snippet)
add_test(NAME tools.readme_snippet COMMAND legqp_readme_snippet)
set_tests_properties(tools.readme_snippet PROPERTIES LABELS tools)
