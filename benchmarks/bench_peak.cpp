// The limit (docs/benchmarks.md, "Flops and this machine's peak"): the double-precision FMA peak of one core of
// this machine, measured by a loop of independent fused multiply-adds; the flop count of one interior-point
// iteration on the reference MPC problems, as a dense-block implementation executes it (the model below); and the
// fraction of the peak that RiccatiIpm and DenseIpm reach, in each mode, on cold solves of the shared problems;
// and the fraction each shared kernel (Cholesky, triangular solve, the small products) reaches alone on the block
// sizes of those problems.
//
// The rate is dense-equivalent: the flops of the dense-block model over the measured time. RiccatiIpm skips the
// structural zeros of A, B and D (docs/ipm.md) and DenseIpm the zero coefficients of the condensed rows in C'G C,
// so both execute fewer flops than they are credited with; the dense count is the yardstick a BLASFEO-style
// implementation of the same iteration (HPIPM's) would be measured against, and a fraction above 100 % would
// mean skipped work, not a faster core.
//
// Usage: legqp_bench_peak [--shared DIR] [--results DIR] [--min-time SECONDS]
// Writes DIR/peak.md (default results/) and prints the same table.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "io/dense_txt.hpp"
#include "io/ocp_json.hpp"
#include "legqp/solvers/dense/dense_ipm.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"

#ifndef LEGQP_SHARED_DIR
#error "LEGQP_SHARED_DIR must be defined by the build"
#endif

namespace {

using Clock = std::chrono::steady_clock;

// The widest vector the build targets (-march=native decides): the FMA loop uses it, as Eigen's kernels do.
#if defined(__AVX512F__)
constexpr int kVectorBytes = 64;
#elif defined(__AVX__)
constexpr int kVectorBytes = 32;
#else
constexpr int kVectorBytes = 16;
#endif
typedef double Lanes __attribute__((vector_size(kVectorBytes)));
constexpr int kLanes = kVectorBytes / 8;

// Keeps a value in a register and opaque to the optimiser (no memory round trip).
template <class T>
void keep(T& v) {
#if defined(__x86_64__)
  asm volatile("" : "+x"(v));
#else
  asm volatile("" : "+m"(v) : : "memory");
#endif
}

// Twelve independent chains of vector FMAs held in registers: more in flight than latency times FMA ports on any
// x86 core of this decade (2 ports x 4-5 cycles), so the loop runs at the FMA throughput limit. The best of the
// timed rounds (a VM's clock and neighbours move single runs).
double fma_peak_gflops(double min_time) {
  Lanes a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, m, c;
  for (int j = 0; j < kLanes; ++j) {
    m[j] = 0.9999999;
    c[j] = 1e-9;
    a0[j] = a1[j] = a2[j] = a3[j] = a4[j] = a5[j] = 1.0 + j;
    a6[j] = a7[j] = a8[j] = a9[j] = a10[j] = a11[j] = 2.0 + j;
  }
  keep(m);
  keep(c);
  double best = 0.0;
  long rounds = 1 << 16;
  for (double spent = 0.0; spent < min_time;) {
    const auto t0 = Clock::now();
    for (long r = 0; r < rounds; ++r) {
      a0 = a0 * m + c, a1 = a1 * m + c, a2 = a2 * m + c, a3 = a3 * m + c, a4 = a4 * m + c, a5 = a5 * m + c;
      a6 = a6 * m + c, a7 = a7 * m + c, a8 = a8 * m + c, a9 = a9 * m + c, a10 = a10 * m + c, a11 = a11 * m + c;
    }
    keep(a0), keep(a1), keep(a2), keep(a3), keep(a4), keep(a5);
    keep(a6), keep(a7), keep(a8), keep(a9), keep(a10), keep(a11);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    spent += s;
    best = std::max(best, 2.0 * 12 * kLanes * static_cast<double>(rounds) / s * 1e-9);
    if (s < 0.05) rounds *= 2;
  }
  return best;
}

// ---- flop model of one interior-point iteration (2 flops per multiply-add, dense blocks) --------------------------

// One stage of the Riccati recursion, factorisation: P B, B'P B, P A, A'P A, A'P B, the barrier terms
// D'G D, D'G C, C'G C, the Cholesky of the nu x nu block, W = (S + B'P A)' L^-T and P = Q + A'P A - W W'.
double riccati_factor_flops(double nx, double nu, double nxn, double ng) {
  return 2 * nxn * nxn * nu + 2 * nu * nu * nxn + 2 * nxn * nxn * nx + 2 * nx * nx * nxn + 2 * nx * nu * nxn +
         2 * ng * (nu * nu + nu * nx + nx * nx) + nu * nu * nu / 3 + nx * nu * nu + 2 * nx * nx * nu;
}
// One Newton solve over a stage (backward and forward sweeps): A'p, B'p, the two triangular solves with L,
// the products with W and P, the dynamics forward, J d and J'(...) for the constraint rows.
double riccati_solve_flops(double nx, double nu, double nxn, double ng) {
  return 4 * nxn * (nu + nx) + 2 * nu * nu + 4 * nx * nu + 2 * nx * nx + 4 * ng * (nu + nx);
}
// The residuals of a stage: R u + S x, Q x + S'u, B'pi, A'pi, the dynamics and J z, J'lam.
double riccati_residual_flops(double nx, double nu, double nxn, double ng) {
  return 2 * (nu * nu + nx * nx + 2 * nu * nx) + 4 * nxn * (nu + nx) + 4 * ng * (nu + nx);
}

struct IterationFlops {
  double factor = 0.0, solve = 0.0, residual = 0.0;
  // An iteration: one factorisation, the predictor's and the corrector's solves, one residual evaluation.
  [[nodiscard]] double iteration() const noexcept { return factor + 2.0 * solve + residual; }
};

template <class Qp>
IterationFlops ocp_flops(const Qp& qp) {
  IterationFlops f;
  legqp::for_each_stage(
      [&](int, const auto& st) {
        using St = std::remove_cvref_t<decltype(st)>;
        const double nx = St::nx, nu = St::nu, nxn = St::nx_next, ng = St::ng;
        f.factor += riccati_factor_flops(nx, nu, nxn, ng);
        f.solve += riccati_solve_flops(nx, nu, nxn, ng);
        f.residual += riccati_residual_flops(nx, nu, nxn, ng);
      },
      qp.stages);
  return f;
}

// DenseIpm on n variables and m rows: M = H + C'G C (rank-one updates on the lower triangle), its Cholesky, two
// Newton solves (two triangular solves and C d, C'(...) each) and the residuals (H x, C x, C'lam).
IterationFlops dense_flops(double n, double m) {
  IterationFlops f;
  f.factor = m * n * n + n * n * n / 3;
  f.solve = 2 * n * n + 4 * m * n;
  f.residual = 2 * n * n + 4 * m * n;
  return f;
}

struct Row {
  std::string solver, problem;
  int iterations = 0, factorizations = 0;
  double median_us = 0.0, flops_iteration = 0.0, counted = 0.0;
};

// A table row from one solve's counts: the probe factorises (and solves once) beside the iterations' own
// factorisations, so the counted flops are factorizations x factor + (2 iterations + 1) solves + (iterations + 1)
// residual evaluations.
Row make_row(std::string solver, std::string problem, const legqp::SolveInfo& info, const IterationFlops& f,
             double us) {
  Row r;
  r.solver = std::move(solver);
  r.problem = std::move(problem);
  r.iterations = info.iterations;
  r.factorizations = info.factorizations;
  r.median_us = us;
  r.flops_iteration = f.iteration();
  r.counted = info.factorizations * f.factor + (2.0 * info.iterations + 1.0) * f.solve +
              (info.iterations + 1.0) * f.residual;
  return r;
}

template <class F>
double median_us(F&& solve, double min_time) {
  std::vector<double> t;
  for (double spent = 0.0; spent < min_time || t.size() < 20;) {
    const auto t0 = Clock::now();
    solve();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    spent += s;
    t.push_back(1e6 * s);
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

template <int N>
void ocp_rows(const std::string& shared, double min_time, std::vector<Row>& rows) {
  using L = legqp::io::MpcFileLayout<N>;
  auto qp = std::make_unique<legqp::OcpQp<L>>();
  std::string err;
  legqp::io::json doc;
  const std::string file = shared + "/data/ocp/qp_N" + std::to_string(N) + ".json";
  if (!legqp::io::read_json_file(file, doc, err) || !legqp::io::load_ocp_qp(doc, *qp, err)) {
    std::fprintf(stderr, "%s: %s\n", file.c_str(), err.c_str());
    std::exit(1);
  }
  const IterationFlops f = ocp_flops(*qp);
  for (legqp::IpmMode m : {legqp::IpmMode::kSpeedAbs, legqp::IpmMode::kSpeed, legqp::IpmMode::kBalance,
                           legqp::IpmMode::kRobust}) {
    auto solver = std::make_unique<legqp::RiccatiIpm<legqp::OcpQp<L>>>(legqp::IpmSettings::for_mode(m));
    auto sol = std::make_unique<legqp::OcpSolution<L>>();
    legqp::SolveInfo info;
    const double us = median_us([&] { info = solver->solve(*qp, *sol); }, min_time);
    rows.push_back(make_row("ipm:" + std::string(legqp::to_string(m)), "qp_N" + std::to_string(N), info, f, us));
  }
}

void dense_rows(const std::string& shared, int n_horizon, double min_time, std::vector<Row>& rows) {
  legqp::io::DenseFile df;
  std::string err;
  const std::string file = shared + "/data/dense/QUADMPC_N" + std::to_string(n_horizon) + ".txt";
  if (!legqp::io::read_dense_file(file, df, err)) {
    std::fprintf(stderr, "%s: %s\n", file.c_str(), err.c_str());
    std::exit(1);
  }
  const auto& qp = df.qp;
  const IterationFlops f = dense_flops(qp.nv(), qp.nin());
  for (legqp::IpmMode m : {legqp::IpmMode::kSpeedAbs, legqp::IpmMode::kSpeed, legqp::IpmMode::kBalance,
                           legqp::IpmMode::kRobust}) {
    legqp::DenseIpm<legqp::io::DynamicDenseQp> solver(qp.nv(), qp.neq(), qp.nin(), legqp::IpmSettings::for_mode(m));
    auto sol = legqp::DenseSolution<legqp::Dynamic, legqp::Dynamic, legqp::Dynamic>::for_problem(qp);
    legqp::SolveInfo info;
    const double us = median_us([&] { info = solver.solve(qp, sol); }, min_time);
    rows.push_back(make_row("dense-ipm:" + std::string(legqp::to_string(m)), "QUADMPC_N" + std::to_string(n_horizon),
                            info, f, us));
  }
}

// ---- the kernels one at a time, on the block sizes the MPC iteration uses --------------------------------------

struct KernelRow {
  std::string kernel, size;
  double flops = 0.0, median_ns = 0.0;
};

// Makes the compiler assume that any memory may have changed.
inline void clobber() {
#if defined(__GNUC__)
  asm volatile("" : : : "memory");
#endif
}

// Lets `p`'s object escape, so that `clobber()` may have changed it as far as the compiler knows.
inline void escape(const void* p) {
#if defined(__GNUC__)
  asm volatile("" : : "g"(p) : "memory");
#else
  (void)p;
#endif
}

// Median of batches of `reps` calls, in nanoseconds per call (one call is far below the clock's resolution).
template <class F>
double median_ns(F&& call, int reps, double min_time) {
  std::vector<double> t;
  for (double spent = 0.0; spent < min_time || t.size() < 20;) {
    const auto t0 = Clock::now();
    for (int r = 0; r < reps; ++r) {
      call();
      clobber();  // the next call reads its inputs again: no work hoisted out of the batch
    }
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    spent += s;
    t.push_back(1e9 * s / reps);
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

// A symmetric positive definite n x n matrix (well conditioned), fixed-size or heap-sized.
template <class M>
void make_spd(M& m) {
  const Eigen::Index n = m.rows();
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) m(i, j) = 1.0 / (1.0 + static_cast<double>(i + j));
  m.diagonal().array() += static_cast<double>(n);
}

// The Cholesky kernels (row loops for fixed blocks: the free inputs of a stage; column axpys for heap blocks: a
// condensed stage, the dense IPM), the triangular solve, and the products of kernels/gemm.hpp the recursion and the
// residuals are made of, each on the sizes of the N = 10 / 20 MPC: 13 states, 12 inputs, 16 friction rows.
template <class Sink>
void kernel_rows(double min_time, std::vector<KernelRow>& rows, Sink& sink) {
  namespace d = legqp::detail;
  {
    legqp::Mat<12, 12> a, l;
    make_spd(a);
    escape(&a);
    rows.push_back({"cholesky_lower", "12 x 12", 12.0 * 12 * 12 / 3, median_ns([&] {
                      l = a;
                      sink += static_cast<double>(d::cholesky_lower(l, 12));
                    }, 2000, min_time)});
    legqp::Vec<12> x = legqp::Vec<12>::Ones();
    rows.push_back({"solve_lower", "12 x 12", 12.0 * 12, median_ns([&] {
                      d::solve_lower(l, x, 12);
                      sink += x[0];
                    }, 4000, min_time)});
  }
  for (int n : {120, 240}) {
    Eigen::MatrixXd a(n, n), l(n, n);
    make_spd(a);
    escape(a.data());
    rows.push_back({"cholesky_lower_cols", std::to_string(n) + " x " + std::to_string(n),
                    static_cast<double>(n) * n * n / 3, median_ns([&] {
                      l = a;
                      sink += static_cast<double>(d::cholesky_lower_cols(l, n));
                    }, 4, min_time)});
  }
  {
    legqp::Mat<13, 13> p = legqp::Mat<13, 13>::Constant(0.5), a = legqp::Mat<13, 13>::Identity(), c;
    legqp::Mat<13, 12> b = legqp::Mat<13, 12>::Constant(0.25), pb;
    legqp::Vec<13> v = legqp::Vec<13>::Ones(), y = legqp::Vec<13>::Zero();
    legqp::Mat<16, 12> dm = legqp::Mat<16, 12>::Constant(0.3);
    legqp::Vec<12> u = legqp::Vec<12>::Ones();
    legqp::Vec<16> g = legqp::Vec<16>::Zero();
    for (const void* q : {static_cast<const void*>(&p), static_cast<const void*>(&a), static_cast<const void*>(&b),
                          static_cast<const void*>(&v), static_cast<const void*>(&y), static_cast<const void*>(&dm),
                          static_cast<const void*>(&u), static_cast<const void*>(&g)})
      escape(q);
    rows.push_back({"gemm_set (P A)", "13 x 13 x 13", 2.0 * 13 * 13 * 13, median_ns([&] {
                      d::gemm_set(c, p, a);
                      sink += c(3, 4);
                    }, 2000, min_time)});
    rows.push_back({"gemm_set (P B)", "13 x 13 x 12", 2.0 * 13 * 13 * 12, median_ns([&] {
                      d::gemm_set(pb, p, b);
                      sink += pb(3, 4);
                    }, 2000, min_time)});
    // The same product on 16 rows: what the state dimension costs when it is not a multiple of the vector width.
    legqp::Mat<16, 16> p16 = legqp::Mat<16, 16>::Constant(0.5), a16 = legqp::Mat<16, 16>::Identity(), c16;
    escape(&p16);
    escape(&a16);
    rows.push_back({"gemm_set (16-row P A)", "16 x 16 x 16", 2.0 * 16 * 16 * 16, median_ns([&] {
                      d::gemm_set(c16, p16, a16);
                      sink += c16(3, 4);
                    }, 2000, min_time)});
    rows.push_back({"gemm_add (P v)", "13 x 13 x 1", 2.0 * 13 * 13, median_ns([&] {
                      d::gemm_add(y, p, v);
                      sink += y[0];
                    }, 8000, min_time)});
    rows.push_back({"gemm_add (D u)", "16 x 12 x 1", 2.0 * 16 * 12, median_ns([&] {
                      d::gemm_add(g, dm, u);
                      sink += g[0];
                    }, 8000, min_time)});
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string shared = LEGQP_SHARED_DIR, results = "results";
  double min_time = 0.5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--shared" || a == "--results" || a == "--min-time") && i + 1 < argc) {
      const std::string v = argv[++i];
      if (a == "--shared") shared = v;
      else if (a == "--results") results = v;
      else min_time = std::atof(v.c_str());
    } else {
      std::fprintf(stderr, "usage: legqp_bench_peak [--shared DIR] [--results DIR] [--min-time SECONDS]\n");
      return 1;
    }
  }
  if (!(min_time > 0.0)) min_time = 0.5;
  const double peak = fma_peak_gflops(min_time);
  std::vector<Row> rows;
  ocp_rows<10>(shared, min_time, rows);
  ocp_rows<20>(shared, min_time, rows);
  dense_rows(shared, 10, min_time, rows);
  dense_rows(shared, 20, min_time, rows);

  std::string out;
  char line[512];
  std::snprintf(line, sizeof line,
                "One core's double-precision FMA peak, measured (%d-byte vectors): %.1f GFLOP/s\n\n"
                "| solver | problem | iterations | factorisations | flops per iteration (model) | median us | "
                "dense-equivalent GFLOP/s | fraction of peak |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n",
                kVectorBytes, peak);
  out += line;
  for (const Row& r : rows) {
    const double gflops = r.counted / (r.median_us * 1e-6) * 1e-9;
    std::snprintf(line, sizeof line, "| %s | %s | %d | %d | %.3g | %.1f | %.2f | %.1f %% |\n", r.solver.c_str(),
                  r.problem.c_str(), r.iterations, r.factorizations, r.flops_iteration, r.median_us, gflops,
                  100.0 * gflops / peak);
    out += line;
  }
  // The kernels alone: what fraction of the peak each reaches on these block sizes, the ceiling of the iteration.
  std::vector<KernelRow> kernels;
  double sink = 0.0;
  kernel_rows(min_time / 4, kernels, sink);
  out += "\nThe kernels alone, on the MPC's block sizes (median of batches, hot caches):\n\n"
         "| kernel | size | flops | median ns | GFLOP/s | fraction of peak |\n| --- | --- | --- | --- | --- | --- |\n";
  for (const KernelRow& k : kernels) {
    const double gflops = k.flops / k.median_ns;
    std::snprintf(line, sizeof line, "| `%s` | %s | %.3g | %.1f | %.2f | %.1f %% |\n", k.kernel.c_str(),
                  k.size.c_str(), k.flops, k.median_ns, gflops, 100.0 * gflops / peak);
    out += line;
  }
  if (!std::isfinite(sink)) out += "\n(a kernel produced a non-finite value)\n";
  std::fputs(out.c_str(), stdout);
  std::error_code ec;
  std::filesystem::create_directories(results, ec);
  std::ofstream(results + "/peak.md") << out;
  return 0;
}
