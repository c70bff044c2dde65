find_package(nlohmann_json 3 REQUIRED)

# Readers of the reference file formats (JSON OCP QPs, dense text QPs): for tools, tests and benchmarks only;
# the library headers under include/legqp need Eigen alone.
add_library(legqp_tools_io INTERFACE)
target_include_directories(legqp_tools_io INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(legqp_tools_io INTERFACE legqp::legqp nlohmann_json::nlohmann_json)

# The solver registry (the tools' runtime table, tools/solver_registry.hpp) and legqp-solve on it. Several TUs so
# the solver instantiations compile in parallel, once for the CLI and the benchmark: sparse OCP solvers, dense
# solvers on runtime-sized files, dense solvers on the fixed-size fully condensed problem per horizon, and the
# partially condensed levels per solver and horizon. LEGQP_EVERY_NP (top level) chooses every level or a subset
# (tools/compiled_np.hpp); PUBLIC, so the CLI, the benchmark and the tests see the same list.
add_library(legqp_solver_registry STATIC registry_ocp.cpp registry_dense.cpp registry_full_n10.cpp
            registry_full_n20.cpp
            registry_partial_ipm_n10.cpp registry_partial_ipm_n20.cpp
            registry_partial_admm_n10.cpp registry_partial_admm_n20.cpp)
target_link_libraries(legqp_solver_registry PUBLIC legqp_tools_io)
target_compile_definitions(legqp_solver_registry PUBLIC LEGQP_EVERY_NP=$<BOOL:${LEGQP_EVERY_NP}>)
legqp_target_warnings(legqp_solver_registry)

add_executable(legqp-solve legqp_solve.cpp)
target_link_libraries(legqp-solve PRIVATE legqp_solver_registry)
legqp_target_warnings(legqp-solve)

# legqp-walk: the closed loop (locomotion controller + MuJoCo plant). Each MPC configuration (walk_mpc_*.cpp) and
# each WBC configuration (walk_wbc.cpp) is compiled once and paired at run time, so the build adds over the MPC
# and WBC choices. LEGQP_WALK_SET says which: `test` (CI: RiccatiIpm at Np = N, Goldfarb-Idnani at Np = 0 and in
# both WBC forms), `paper` (scripts/bench's default sweep: every MPC solver at Np = N and Np = 0 only,
# Goldfarb-Idnani in the WBC, which is all that sweep runs) or `full` (every solver at every level of the
# registry's Np subset, every dense solver in both WBC forms).
set(LEGQP_WALK_SET "full" CACHE STRING "legqp-walk's compiled configurations: test, paper or full")
set_property(CACHE LEGQP_WALK_SET PROPERTY STRINGS test paper full)
if(NOT LEGQP_WALK_SET MATCHES "^(test|paper|full)$")
  message(FATAL_ERROR "LEGQP_WALK_SET must be test, paper or full, not '${LEGQP_WALK_SET}'")
endif()
if(LEGQP_WALK_SET STREQUAL "test")
  set(legqp_walk_all_solvers 0)
else()
  set(legqp_walk_all_solvers 1)
endif()
if(LEGQP_WALK_SET STREQUAL "full")
  set(legqp_walk_all_levels 1)
  set(legqp_walk_all_wbc 1)
else()
  set(legqp_walk_all_levels 0)
  set(legqp_walk_all_wbc 0)
endif()
if(TARGET legqp_sim)
  add_library(legqp_walk_models STATIC walk/walk_mpc_ocp.cpp walk/walk_mpc_dense_n10.cpp walk/walk_mpc_dense_n20.cpp
              walk/walk_wbc.cpp)
  target_include_directories(legqp_walk_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/walk)
  target_link_libraries(legqp_walk_models PUBLIC legqp_tools_io)
  target_compile_definitions(legqp_walk_models PUBLIC LEGQP_EVERY_NP=$<BOOL:${LEGQP_EVERY_NP}>
                             LEGQP_WALK_ALL_SOLVERS=${legqp_walk_all_solvers}
                             LEGQP_WALK_ALL_LEVELS=${legqp_walk_all_levels}
                             LEGQP_WALK_ALL_WBC=${legqp_walk_all_wbc})
  legqp_target_warnings(legqp_walk_models)

  add_executable(legqp-walk walk/legqp_walk.cpp)
  target_link_libraries(legqp-walk PRIVATE legqp_walk_models legqp::sim)
  target_compile_definitions(legqp-walk PRIVATE LEGQP_DEFAULT_MODEL="${LEGQP_SHARED_DIR}/models/go2/go2.xml")
  legqp_target_warnings(legqp-walk)

  # legqp-replay: the recorded QPs of a run (legqp-walk --record) through any compiled MPC configuration.
  add_executable(legqp-replay walk/legqp_replay.cpp)
  target_link_libraries(legqp-replay PRIVATE legqp_walk_models legqp::sim)
  legqp_target_warnings(legqp-replay)
endif()
