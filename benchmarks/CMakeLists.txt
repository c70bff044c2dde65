# Benchmarks (LEGQP_BUILD_BENCHMARKS=ON; scripts/bench builds and runs them). Google Benchmark, Debian's libbenchmark-dev.
find_package(benchmark REQUIRED)

# The harness runs every entry of tools/solver_registry.hpp.
add_executable(legqp_bench_ocp bench_ocp.cpp)
target_link_libraries(legqp_bench_ocp PRIVATE legqp_solver_registry benchmark::benchmark)
target_compile_definitions(legqp_bench_ocp PRIVATE LEGQP_SHARED_DIR="${LEGQP_SHARED_DIR}")
legqp_target_warnings(legqp_bench_ocp)

# The paper's Fig. 3: every IPM mode at every compiled condensing level (LEGQP_EVERY_NP, tools/compiled_np.hpp).
add_executable(legqp_bench_condensing bench_condensing.cpp)
target_link_libraries(legqp_bench_condensing PRIVATE legqp_solver_registry benchmark::benchmark)
target_compile_definitions(legqp_bench_condensing PRIVATE LEGQP_SHARED_DIR="${LEGQP_SHARED_DIR}")
legqp_target_warnings(legqp_bench_condensing)

# The limit: one core's FMA peak, the flops of an IPM iteration on the reference layouts, the fraction reached.
add_executable(legqp_bench_peak bench_peak.cpp)
target_link_libraries(legqp_bench_peak PRIVATE legqp_tools_io)
target_compile_definitions(legqp_bench_peak PRIVATE LEGQP_SHARED_DIR="${LEGQP_SHARED_DIR}")
legqp_target_warnings(legqp_bench_peak)

# The paper's Fig. 5: whole-body controller time per cycle (build + solve) for every dense solver, both forms.
add_executable(legqp_bench_wbc bench_wbc.cpp)
target_link_libraries(legqp_bench_wbc PRIVATE legqp::legqp benchmark::benchmark)
legqp_target_warnings(legqp_bench_wbc)
