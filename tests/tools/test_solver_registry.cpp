// The tools' run harness (tools/solver_registry.hpp, tools/problem_instance.hpp): file loading and horizon dispatch,
// option handling, and what cold and warm runs hand to a solver. A recording solver (test double) stands in for a
// real one so that the harness's own behaviour is what is checked; real solvers are run by the tools.cli.* tests.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "solver_registry.hpp"
#include "test_paths.hpp"

namespace {

using legqp::Status;
using legqp::WarmStart;
namespace tools = legqp::tools;

struct RecordingSettings {
  double tol = 1.0;
  int max_iter = 7;
};

/// What the recording solver saw on each call.
struct Call {
  WarmStart ws;
  double u_in;   // sol.stage<1>().u[0] on entry
  double b0_0;   // qp.stage<0>().b[0]
  double tol;
  int max_iter;
};
std::vector<Call> g_calls;

template <class Qp>
class RecordingSolver {
 public:
  using Problem = Qp;
  using Solution = legqp::OcpSolution<typename Qp::layout>;
  using Settings = RecordingSettings;
  explicit RecordingSolver(const Settings& s) : settings_(s) {}
  legqp::SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone) noexcept {
    g_calls.push_back({ws, sol.template stage<1>().u[0], qp.template stage<0>().b[0], settings_.tol, settings_.max_iter});
    sol.template stage<1>().u[0] = 100.0 + static_cast<double>(g_calls.size());  // marks what this call returned
    legqp::SolveInfo info;
    info.status = Status::kSolved;
    info.iterations = static_cast<int>(g_calls.size());
    return info;
  }
  Settings& settings() noexcept { return settings_; }
  [[nodiscard]] legqp::KktTolerance kkt_tolerance() const noexcept { return legqp::KktTolerance::uniform(1e-6); }

 private:
  Settings settings_;
};

}  // namespace

template <>
struct legqp::tools::OptionFields<RecordingSettings> {
  static constexpr std::array tol{&RecordingSettings::tol};
  static constexpr auto max_iter = &RecordingSettings::max_iter;
};

namespace {

tools::ProblemInstance load_n10() {
  tools::ProblemInstance p;
  std::string err;
  EXPECT_TRUE(tools::load_ocp_instance(legqp::test::shared_path("data/ocp/qp_N10.json"), p, err)) << err;
  return p;
}

tools::SolverEntry recording_entry() {
  return tools::ocp_solver_entry<RecordingSolver>("rec:test", "recording double", RecordingSettings{});
}

}  // namespace

TEST(ToolsSampleStats, MedianAndNearestRankP90) {
  std::vector<double> odd{5, 1, 3};
  auto s = tools::sample_stats(odd);
  EXPECT_EQ(s.median, 3.0);
  EXPECT_EQ(s.min, 1.0);
  std::vector<double> ten{10, 9, 8, 7, 6, 5, 4, 3, 2, 1};
  s = tools::sample_stats(ten);
  EXPECT_EQ(s.median, 5.5);
  EXPECT_EQ(s.p90, 9.0);
  std::vector<double> none;
  s = tools::sample_stats(none);
  EXPECT_EQ(s.median, 0.0);
  EXPECT_EQ(s.p90, 0.0);
}

TEST(ToolsProblemInstance, LoadsReferenceFilesIntoTheirHorizon) {
  const auto p = load_n10();
  EXPECT_EQ(p.N, 10);
  EXPECT_TRUE(p.is_ocp());
  EXPECT_FALSE(p.is_dense());
  EXPECT_EQ(p.name, "qp_N10");
  ASSERT_TRUE((std::holds_alternative<std::shared_ptr<const tools::FileOcpQp<10>>>(p.data)));
  EXPECT_EQ(legqp::validate(*std::get<std::shared_ptr<const tools::FileOcpQp<10>>>(p.data)), legqp::DataCheck::kValid);

  tools::ProblemInstance d;
  std::string err;
  ASSERT_TRUE(tools::load_dense_instance(legqp::test::shared_path("data/maros/HS21.txt"), d, err)) << err;
  EXPECT_TRUE(d.is_dense());
  EXPECT_FALSE(d.is_ocp());
  EXPECT_EQ(d.name, "HS21");
}

TEST(ToolsProblemInstance, RefusesHorizonsNotCompiledAndBadFiles) {
  tools::ProblemInstance p;
  std::string err;
  EXPECT_FALSE(tools::load_ocp_instance(std::string(LEGQP_TOOLS_TEST_DATA) + "/horizon7.json", p, err));
  EXPECT_NE(err.find("N = 7 is not compiled in"), std::string::npos) << err;
  EXPECT_NE(err.find("10, 20"), std::string::npos) << err;
  err.clear();
  EXPECT_FALSE(tools::load_ocp_instance(std::string(LEGQP_TOOLS_TEST_DATA) + "/malformed.json", p, err));
  EXPECT_NE(err.find("not valid JSON"), std::string::npos) << err;
  err.clear();
  EXPECT_FALSE(tools::load_ocp_instance(std::string(LEGQP_TOOLS_TEST_DATA) + "/n10_wrong_nu.json", p, err));
  EXPECT_NE(err.find("'nu' is not 12"), std::string::npos) << err;
  EXPECT_FALSE(tools::with_horizon(15, [](auto) {}));
  int seen = 0;
  EXPECT_TRUE(tools::with_horizon(20, [&](auto h) { seen = decltype(h)::value; }));
  EXPECT_EQ(seen, 20);
}

TEST(ToolsHarness, ColdRunsStartFromScratchOnTheProblemAsRead) {
  const auto p = load_n10();
  const double b0 = std::get<std::shared_ptr<const tools::FileOcpQp<10>>>(p.data)->stage<0>().b[0];
  g_calls.clear();
  std::string err;
  tools::RunOptions o;
  o.tol = 1e-9;
  o.max_iter = 3;
  auto run = recording_entry().prepare(p, o, err);
  ASSERT_NE(run, nullptr) << err;
  EXPECT_TRUE(g_calls.empty());  // a cold run does not solve at preparation
  tools::RunResult r;
  const auto times = tools::time_solves(*run, 4, r);
  EXPECT_EQ(times.size(), 4u);
  ASSERT_EQ(g_calls.size(), 4u);
  for (const auto& c : g_calls) {
    EXPECT_EQ(c.ws, WarmStart::kNone);
    EXPECT_EQ(c.b0_0, b0);
    EXPECT_EQ(c.tol, 1e-9);  // the generic options reached the settings
    EXPECT_EQ(c.max_iter, 3);
  }
  EXPECT_EQ(r.status, Status::kSolved);
  EXPECT_EQ(r.iterations, 4);
  EXPECT_EQ(r.N, 10);
  EXPECT_EQ(r.np, 10);
  EXPECT_GT(r.kkt.max(), 0.0);  // the recorded point is no optimum, and the shared residual says so
}

TEST(ToolsHarness, WarmRunsRestartFromTheUnperturbedSolutionOfAPerturbedProblem) {
  const auto p = load_n10();
  const double b0 = std::get<std::shared_ptr<const tools::FileOcpQp<10>>>(p.data)->stage<0>().b[0];
  ASSERT_NE(b0, 0.0);
  g_calls.clear();
  std::string err;
  tools::RunOptions o;
  o.warm = true;
  o.warm_perturb = 0.05;
  auto run = recording_entry().prepare(p, o, err);
  ASSERT_NE(run, nullptr) << err;
  ASSERT_EQ(g_calls.size(), 1u);  // the cold solve of the unperturbed problem
  EXPECT_EQ(g_calls[0].ws, WarmStart::kNone);
  EXPECT_EQ(g_calls[0].b0_0, b0);
  tools::RunResult r;
  tools::time_solves(*run, 3, r);
  ASSERT_EQ(g_calls.size(), 4u);
  for (std::size_t i = 1; i < g_calls.size(); ++i) {
    EXPECT_EQ(g_calls[i].ws, WarmStart::kPrimalDual);
    EXPECT_EQ(g_calls[i].u_in, 101.0);  // the first solve's output, restored before every timed solve
    EXPECT_DOUBLE_EQ(g_calls[i].b0_0, b0 * 1.05);
  }
  EXPECT_EQ(r.warm_start_from, Status::kSolved);
}

TEST(ToolsHarness, RefusesOptionsAndProblemsAnEntryCannotTake) {
  const auto p = load_n10();
  std::string err;
  tools::RunOptions o;
  o.polish = true;
  EXPECT_EQ(recording_entry().prepare(p, o, err), nullptr);
  EXPECT_NE(err.find("no polishing step"), std::string::npos) << err;
  o = {};
  o.np = 11;
  EXPECT_EQ(recording_entry().prepare(p, o, err), nullptr);
  EXPECT_NE(err.find("at most N = 10"), std::string::npos) << err;

  tools::ProblemInstance d;
  ASSERT_TRUE(tools::load_dense_instance(legqp::test::shared_path("data/maros/HS21.txt"), d, err)) << err;
  EXPECT_EQ(recording_entry().prepare(d, {}, err), nullptr);
  EXPECT_NE(err.find("takes OCP problems"), std::string::npos) << err;
}
