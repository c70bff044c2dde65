// legqp-replay: solves the MPC QPs a closed-loop run recorded (legqp-walk --record) in order, with any compiled
// MPC configuration, cold or each warm-started from the previous solution, and prints one JSON line of
// statistics. These are the very QPs of a closed loop (B changes every cycle with the footholds and the yaw, so
// a dense solver refactorises), which isolated QPs cannot show. Usage: docs/walking.md (and --help).

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_args.hpp"
#include "io/ocp_json.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/sim/closed_loop.hpp"  // stand_pose
#include "walk_entries.hpp"

namespace {

using namespace legqp;
using namespace legqp::tools::walk;

constexpr const char* kUsage = R"(usage: legqp-replay --qps FILE.jsonl --solver NAME [--np K] [--warm sequence|cold]
                    [--skip K] [--count M]

Solves the recorded MPC QPs of FILE (legqp-walk --record) in order and prints one JSON line: solved count,
failures, median / p90 / max time (condense + solve + expand), iterations, the largest KKT residual of the sparse
problems, and the largest difference of the first forces from the recorded ones.

  --qps FILE      one recorded QP per line (its horizon is read from the file)
  --solver NAME   an MPC solver of legqp-walk --list
  --np K          condensing blocks (default N, sparse; 0 for the dense solvers)
  --warm MODE     cold (default): every solve from scratch; sequence: each from the previous solution
  --skip K        start at the (K+1)-th recorded QP (default 0); skipped lines are not parsed
  --count M       solve at most M QPs (default all)
)";

[[noreturn]] void fail(const std::string& msg, int code = 2) {
  legqp::tools::exit_with_message("legqp-replay", msg, code);
}

struct Args {
  std::string qps, solver;
  int np = -1, skip = 0, count = -1;
  bool sequence = false;
};

Args parse_args(int argc, char** argv) {
  Args a;
  legqp::tools::ArgWalker args("legqp-replay", argc, argv, kUsage);
  while (args.next()) {
    if (args.is("--qps")) {
      a.qps = args.value();
    } else if (args.is("--solver")) {
      a.solver = args.value();
    } else if (args.is("--np")) {
      a.np = args.int_value(0, 20);
    } else if (args.is("--skip")) {
      a.skip = args.int_value(0, 100000000);
    } else if (args.is("--count")) {
      a.count = args.int_value(1, 100000000);
    } else if (args.is("--warm")) {
      const std::string& v = args.value();
      if (v == "sequence") a.sequence = true;
      else if (v != "cold") fail("--warm must be sequence or cold, got '" + v + "'");
    } else {
      args.unknown();
    }
  }
  if (a.qps.empty()) fail("--qps FILE is required");
  if (a.solver.empty()) fail("--solver NAME is required (legqp-walk --list shows them)");
  return a;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return v[std::min(n - 1, static_cast<std::size_t>(std::ceil(p * static_cast<double>(n))) - (p > 0 ? 1 : 0))];
}

template <int N>
int replay(const Args& a, std::ifstream& in, std::string first_line) {
  const int np = a.np < 0 ? N : a.np;
  const MpcEntry<N>* e = find_mpc<N>(a.solver, np);
  if (!e) fail("no MPC configuration '" + a.solver + "' at N = " + std::to_string(N) + ", --np " + std::to_string(np) +
               " is compiled in (legqp-walk --list)");
  auto mpc = e->make(go2_srbd_params(sim::stand_pose(0.30)));
  auto qp = std::make_unique<OcpQp<MpcLayout<N>>>();
  std::vector<double> times, qp_times;
  int solved = 0, inaccurate = 0, failures = 0, it_max = 0, compared = 0, line_no = 0;
  double it_sum = 0.0, kkt_max = 0.0, du_max = 0.0;
  bool have_previous = false;
  std::string line = std::move(first_line);
  do {
    ++line_no;
    if (line.empty() || line_no <= a.skip) continue;
    if (a.count >= 0 && static_cast<int>(times.size()) >= a.count) break;
    nlohmann::json doc;
    try {
      doc = nlohmann::json::parse(line);
    } catch (const std::exception& ex) {
      fail("line " + std::to_string(line_no) + " is not JSON: " + ex.what(), 1);
    }
    std::string err;
    if (!io::load_ocp_qp(doc, *qp, err)) fail("line " + std::to_string(line_no) + ": " + err, 1);
    const WarmStart ws = a.sequence && have_previous ? WarmStart::kPrimalDual : WarmStart::kNone;
    const SolveInfo info = mpc->solve_problem(*qp, ws);
    times.push_back(mpc->condense_us() + mpc->solve_us() + mpc->expand_us());
    qp_times.push_back(mpc->solve_us());
    it_sum += info.iterations;
    it_max = std::max(it_max, info.iterations);
    if (info.ok()) {
      ++solved;
      have_previous = true;
      kkt_max = std::max(kkt_max, kkt_residual(mpc->problem(), mpc->solution()).max());
      // Against the recording: the first forces of the run's own solve, where that one was solved too.
      if (doc.contains("u0") && doc.value("status", "") == "solved") {
        const auto& u = doc.at("u0");
        for (int i = 0; i < kSrbdNu && i < static_cast<int>(u.size()); ++i)
          du_max = std::max(du_max, std::abs(u[i].get<double>() - mpc->first_forces()[i]));
        ++compared;
      }
    } else if (info.usable()) {
      ++inaccurate;  // the solver's own test passed, the KKT contract did not: applied, as the controller does
      have_previous = true;
    } else {
      ++failures;
      have_previous = false;  // the next solve starts cold, as the controller does after a failure
    }
  } while (std::getline(in, line));
  const int n = static_cast<int>(times.size());
  nlohmann::ordered_json j;
  j["qps"] = a.qps;
  j["solver"] = a.solver;
  j["horizon"] = N;
  j["np"] = np;
  j["warm"] = a.sequence ? "sequence" : "cold";
  j["skip"] = a.skip;
  j["problems"] = n;
  j["solved"] = solved;
  j["inaccurate"] = inaccurate;
  j["failures"] = failures;
  j["median_us"] = percentile(times, 0.5);
  j["p90_us"] = percentile(times, 0.9);
  j["max_us"] = n ? *std::max_element(times.begin(), times.end()) : 0.0;
  j["qp_median_us"] = percentile(qp_times, 0.5);
  j["iterations_mean"] = n ? it_sum / n : 0.0;
  j["iterations_max"] = it_max;
  j["max_kkt"] = kkt_max;
  j["compared"] = compared;
  j["max_u0_diff"] = du_max;
  std::cout << j.dump() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse_args(argc, argv);
  std::ifstream in(a.qps);
  if (!in) fail("cannot open '" + a.qps + "'", 1);
  std::string first;
  if (!std::getline(in, first)) fail("'" + a.qps + "' is empty", 1);
  std::int64_t n = 0;  // 64 bits: an N of 2^32 + 10 must not wrap to 10
  try {
    n = nlohmann::json::parse(first).at("N").get<std::int64_t>();
  } catch (const std::exception& ex) {
    fail("the first line of '" + a.qps + "' is not a recorded QP with a horizon 'N': " + ex.what(), 1);
  }
  if (n == 10) return replay<10>(a, in, first);
  if (n == 20) return replay<20>(a, in, first);
  fail("recorded horizon N = " + std::to_string(n) + " is not compiled in (10, 20)", 1);
}
