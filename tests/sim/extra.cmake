# The MuJoCo plant and the scenario files. Included from legqp_add_test_folder(sim ...) in tests/CMakeLists.txt
# (function scope). Without MuJoCo there is no legqp::sim target (top-level CMakeLists.txt) and the folder is skipped.
if(NOT TARGET legqp::sim)
  message(STATUS "legqp: no legqp::sim (MuJoCo), tests/sim (legqp_test_sim) skipped")
  set(legqp_skip_folder TRUE)
else()
  add_library(legqp_test_sim_deps INTERFACE)
  # legqp::sim links libmujoco directly (-lmujoco), not through MuJoCo's broken CMake config.
  target_link_libraries(legqp_test_sim_deps INTERFACE legqp::sim)
  # The closed-loop tests run the configurations legqp-walk compiles (tools/walk).
  if(TARGET legqp_walk_models)
    target_link_libraries(legqp_test_sim_deps INTERFACE legqp_walk_models)
  endif()
  # The shipped scenarios, and the malformed scenario files of the reader's tests.
  target_compile_definitions(legqp_test_sim_deps INTERFACE
                             LEGQP_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/benchmarks/scenarios"
                             LEGQP_SIM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/sim/data")
endif()

# --- legqp-walk ----------------------------------------------------------------------------------------------
if(TARGET legqp-walk)
  set(walk $<TARGET_FILE:legqp-walk>)
  set(sc ${PROJECT_SOURCE_DIR}/benchmarks/scenarios)
  set(short ${CMAKE_CURRENT_SOURCE_DIR}/sim/walk_data)
  # A few simulated seconds of both scenarios through the CLI, the paper's default configuration.
  add_test(NAME sim.walk.trot_short COMMAND ${walk} --scenario ${short}/trot_short.json --quiet)
  add_test(NAME sim.walk.stand_short COMMAND ${walk} --scenario ${short}/stand_short.json --horizon 20 --wbc full
           --latency fixed:2 --quiet)
  # The authors' stand preset by name: the JSON line reports the weights the run used.
  add_test(NAME sim.walk.stand_paper_weights COMMAND ${walk} --scenario ${short}/stand_short.json
           --stand-weights paper --latency none --quiet)
  set_tests_properties(sim.walk.trot_short sim.walk.stand_short sim.walk.stand_paper_weights PROPERTIES LABELS sim
                       PASS_REGULAR_EXPRESSION "\"fell\":false,.*\"failures\":0,")
  set_tests_properties(sim.walk.stand_paper_weights PROPERTIES
                       PASS_REGULAR_EXPRESSION "\"stand_weights\":\\[30.0,30.0,30.0,30.0,30.0,30.0,1.0,1.0,1.0,.*\"fell\":false")
  # --log writes one row per MPC cycle; two runs at latency none write the same file.
  add_test(NAME sim.walk.log_repeatable
           COMMAND ${CMAKE_COMMAND} -DWALK=${walk} -DSCENARIO=${short}/trot_short.json
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/walk_logs -P ${CMAKE_CURRENT_SOURCE_DIR}/sim/walk_twice.cmake)
  set_tests_properties(sim.walk.log_repeatable PROPERTIES LABELS sim)
  # --record and legqp-replay on the recorded sequence.
  if(TARGET legqp-replay)
    add_test(NAME sim.walk.record_and_replay
             COMMAND ${CMAKE_COMMAND} -DWALK=${walk} -DREPLAY=$<TARGET_FILE:legqp-replay>
                     -DSCENARIO=${short}/trot_short.json -DWORK=${CMAKE_CURRENT_BINARY_DIR}/walk_replay
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/sim/replay_check.cmake)
    set_tests_properties(sim.walk.record_and_replay PROPERTIES LABELS sim)
  endif()
  # The sweep driver (scripts/sweep_walk.py) on two short experiments: it resumes where it stopped.
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME sim.sweep.resumes
             COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE} -DDRIVER=${PROJECT_SOURCE_DIR}/scripts/sweep_walk.py
                     -DWALK=${walk} -DSCENARIO_DIR=${short} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/sweep_resume
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/sim/sweep_resume.cmake)
    set_tests_properties(sim.sweep.resumes PROPERTIES LABELS sim)
  endif()
  # Bad arguments and files: a message and exit code 2, never a crash.
  set(bad_cases
      "unknown_option|--scenario|${sc}/trot.json|--bogus"
      "missing_scenario|--mpc|ipm:speed_abs"
      "bad_horizon|--scenario|${sc}/trot.json|--horizon|15"
      "np_over_n|--scenario|${sc}/trot.json|--np|11"
      "bad_latency|--scenario|${sc}/trot.json|--latency|scale:-1"
      "bad_wbc|--scenario|${sc}/trot.json|--wbc|half"
      "unknown_mpc|--scenario|${sc}/trot.json|--mpc|simplex"
      "unknown_wbc_solver|--scenario|${sc}/trot.json|--wbc-solver|simplex"
      "short_stand_weights|--scenario|${sc}/stand.json|--stand-weights|30,30,30"
      "negative_move_weights|--scenario|${sc}/trot.json|--move-weights|20,200,50,0,0,100,0.2,0.2,0.8,20,20,-1"
      "bad_stand_weights|--scenario|${sc}/stand.json|--stand-weights|30,30,30,30,30,30,1,1,1,1,1,x"
      "bad_scenario|--scenario|${CMAKE_CURRENT_SOURCE_DIR}/sim/data/unknown_gait.json")
  foreach(case ${bad_cases})
    string(FIND "${case}" "|" bar)
    string(SUBSTRING "${case}" 0 ${bar} name)
    math(EXPR from "${bar} + 1")
    string(SUBSTRING "${case}" ${from} -1 argv)
    add_test(NAME sim.walk.refuses_${name}
             COMMAND ${CMAKE_COMMAND} -DEXE=${walk} "-DARGS=${argv}" "-DEXPECT=legqp-walk: "
                     -P ${PROJECT_SOURCE_DIR}/tests/tools/expect_failure.cmake)
    set_tests_properties(sim.walk.refuses_${name} PROPERTIES LABELS sim)
  endforeach()
endif()
