# Records the MPC and WBC QPs of a short trot (legqp-walk --record, --record-wbc, latency none) and replays them (legqp-replay): with
# the solver that recorded them, cold as the controller ran it, the first forces must come back to 1e-9, and warm
# along the sequence every QP must be solved; a dense
# solver on the fully condensed QPs, cold and warm-started along the sequence, must solve every one to a sparse
# KKT residual of 1e-6. Run with cmake -P (WALK, REPLAY, SCENARIO, WORK set).
file(MAKE_DIRECTORY ${WORK})
set(rec ${WORK}/trot.jsonl)
set(rec_wbc ${WORK}/trot_wbc.jsonl)
execute_process(COMMAND ${WALK} --scenario ${SCENARIO} --latency none --record ${rec} --record-wbc ${rec_wbc} --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "legqp-walk --record failed (${rc}): ${out} ${err}")
endif()
string(JSON solves GET "${out}" mpc_stats solves)
file(STRINGS ${rec} lines)
list(LENGTH lines n)
if(NOT n EQUAL solves)
  message(FATAL_ERROR "the recording has ${n} lines for ${solves} MPC solves")
endif()
# --record-wbc: one dense QP per WBC cycle.
string(JSON cycles GET "${out}" wbc_stats cycles)
file(STRINGS ${rec_wbc} wbc_lines)
list(LENGTH wbc_lines nw)
if(NOT nw EQUAL cycles)
  message(FATAL_ERROR "the WBC recording has ${nw} lines for ${cycles} WBC cycles")
endif()
list(GET wbc_lines 0 first_wbc)
string(JSON wbc_format GET "${first_wbc}" format)
string(JSON wbc_nv GET "${first_wbc}" nv)
if(NOT wbc_format STREQUAL "legqp-dense-qp-1" OR NOT wbc_nv EQUAL 30)
  message(FATAL_ERROR "the WBC recording's first line is not a reduced-TSID dense QP: ${wbc_format}, nv ${wbc_nv}")
endif()

function(replay solver np warm)
  execute_process(COMMAND ${REPLAY} --qps ${rec} --solver ${solver} --np ${np} --warm ${warm}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "legqp-replay ${solver} failed (${rc}): ${out} ${err}")
  endif()
  message(STATUS "${solver} np ${np} ${warm}: ${out}")
  foreach(key problems failures max_kkt max_u0_diff compared)
    string(JSON v GET "${out}" ${key})
    set(${key} ${v} PARENT_SCOPE)
  endforeach()
endfunction()

# The recording solver, cold as in the run: the same solutions.
replay(ipm:speed_abs 10 cold)
if(NOT problems EQUAL n OR NOT failures EQUAL 0 OR NOT compared EQUAL n)
  message(FATAL_ERROR "same-solver replay: ${problems} problems, ${failures} failures, ${compared} compared of ${n}")
endif()
if(max_u0_diff GREATER 1e-9)
  message(FATAL_ERROR "same-solver replay: first forces differ by ${max_u0_diff} N from the recording")
endif()
# The recording solver warm-started along the sequence, as a controller with mpc_warm runs it: every QP solved
# (a quarter of these warm starts once stalled where the contact schedule moved the fixed inputs).
replay(ipm:speed_abs 10 sequence)
if(NOT problems EQUAL n OR NOT failures EQUAL 0)
  message(FATAL_ERROR "warm-started replay: ${problems} problems, ${failures} failures")
endif()
# Another solver family on the fully condensed QPs, cold and along the sequence.
foreach(warm cold sequence)
  replay(goldfarb-idnani 0 ${warm})
  if(NOT failures EQUAL 0 OR max_kkt GREATER 1e-6)
    message(FATAL_ERROR "goldfarb-idnani ${warm}: ${failures} failures, largest KKT residual ${max_kkt}")
  endif()
endforeach()
message(STATUS "replay checks passed on ${n} recorded QPs")
