// legqp-walk: one closed-loop run of a scenario, the Go2 in MuJoCo driven by the MPC + WBC controller.
// Usage and output fields: docs/walking.md (and --help).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_args.hpp"
#include "io/ocp_json_write.hpp"
#include "io/scenario_json.hpp"
#include "power/power_meter.hpp"
#include "legqp/sim/closed_loop.hpp"
#include "walk_entries.hpp"

namespace {

using namespace legqp;
using namespace legqp::tools::walk;

constexpr const char* kUsage = R"(usage: legqp-walk --scenario FILE [options]

Runs the scenario in closed loop (MuJoCo Go2 at 1 kHz, WBC at 500 Hz, MPC at 100 Hz) and prints one JSON line.

  --scenario FILE     scenario JSON (benchmarks/scenarios/, format in docs/walking.md)
  --mpc NAME          MPC solver, a legqp-solve name (default ipm:speed_abs); --list shows the compiled ones
  --horizon N         10 or 20 (default 10)
  --np K              condensing blocks: N sparse (default), 1..N-1 partial, 0 dense
  --wbc FORM          reduced (default) or full
  --wbc-solver NAME   dense solver of the WBC (default goldfarb-idnani)
  --latency L         none | measured (default) | scale:K | fixed:MS : when an MPC result reaches the WBC
  --log FILE.csv      one row per MPC cycle
  --record FILE.jsonl every MPC QP of the run, one per line (OCP JSON, x0 kept as data), for legqp-replay
  --record-wbc FILE.jsonl  every WBC QP of the run, one per line (dense QP JSON with its solution x)
  --stand-weights W   MPC weights of the stand mode: 'paper' (the authors' 30 x 6, 1 x 6) or 12 comma-separated
                      numbers (roll, pitch, yaw, x, y, z, wx, wy, wz, vx, vy, vz); default legqp's
                      30 x 6, 0.3, 0.3, 1 x 4 (docs/walking.md, deviations)
  --move-weights W    the same for the move mode: 'paper' (the default) or 12 numbers
  --model FILE        MuJoCo model (default ../shared/models/go2/go2.xml of the source tree)
  --quiet             no progress line
  --list              the compiled MPC and WBC configurations
  --help              this text
)";

[[noreturn]] void fail(const std::string& msg, int code = 2) {
  legqp::tools::exit_with_message("legqp-walk", msg, code);
}

struct Args {
  std::string scenario, mpc = "ipm:speed_abs", wbc = "reduced", wbc_solver = "goldfarb-idnani", log, model, record,
              record_wbc;
  int horizon = 10, np = -1;
  sim::LatencyModel latency{};
  MpcWeights stand_weights = MpcWeights::stand_responsive(), move_weights = MpcWeights::move();
  bool quiet = false, list = false;
};

Args parse_args(int argc, char** argv) {
  Args a;
  legqp::tools::ArgWalker args("legqp-walk", argc, argv, kUsage);
  while (args.next()) {
    if (args.is("--scenario")) {
      a.scenario = args.value();
    } else if (args.is("--mpc")) {
      a.mpc = args.value();
    } else if (args.is("--horizon")) {
      const std::string& v = args.value();
      if (v != "10" && v != "20") fail("--horizon must be 10 or 20, got '" + v + "'");
      a.horizon = v == "10" ? 10 : 20;
    } else if (args.is("--np")) {
      a.np = args.int_value(0, 20);
    } else if (args.is("--wbc")) {
      a.wbc = args.value();
      if (a.wbc != "reduced" && a.wbc != "full") fail("--wbc must be reduced or full, got '" + a.wbc + "'");
    } else if (args.is("--wbc-solver")) {
      a.wbc_solver = args.value();
    } else if (args.is("--latency")) {
      std::string err;
      if (!sim::LatencyModel::parse(args.value(), a.latency, err)) fail(err);
    } else if (args.is("--log")) {
      a.log = args.value();
    } else if (args.is("--record")) {
      a.record = args.value();
    } else if (args.is("--record-wbc")) {
      a.record_wbc = args.value();
    } else if (args.is("--stand-weights") || args.is("--move-weights")) {
      const bool stand = args.is("--stand-weights");
      const std::string& v = args.value();
      MpcWeights& w = stand ? a.stand_weights : a.move_weights;
      std::vector<double> x;
      if (v == "paper") {
        w = stand ? MpcWeights::stand() : MpcWeights::move();
      } else if (legqp::tools::parse_numbers(v, 12, 0.0, x)) {
        std::copy(x.begin(), x.end(), w.w.begin());
      } else {
        fail(args.key() + " needs 'paper' or 12 comma-separated finite numbers >= 0, got '" + v + "'");
      }
    } else if (args.is("--model")) {
      a.model = args.value();
    } else if (args.is("--quiet")) {
      a.quiet = true;
    } else if (args.is("--list")) {
      a.list = true;
    } else {
      args.unknown();
    }
  }
  if (a.np < 0) a.np = a.horizon;
  if (a.np > a.horizon) fail("--np " + std::to_string(a.np) + " is more blocks than the horizon N = " + std::to_string(a.horizon));
  return a;
}

template <int N>
void list_mpc() {
  for (const auto& e : mpc_entries<N>()) std::printf("mpc  N = %-2d np = %-2d %s\n", N, e.np, e.solver.c_str());
}

struct Stats {
  double mean = 0.0, median = 0.0, p90 = 0.0, max = 0.0;
};
Stats stats(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.p90 = v[std::min(n - 1, static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(n))) - 1)];
  s.max = v.back();
  return s;
}

void write_log(const std::string& path, const sim::RunOutcome& r) {
  std::ofstream f(path);
  if (!f) fail("cannot write the log '" + path + "'", 1);
  f << "t,roll,pitch,yaw,px,py,pz,wx,wy,wz,vx,vy,vz,cmd_vx,cmd_vy,cmd_wz,cmd_z,cmd_roll,cmd_pitch,"
       "c_fl,c_fr,c_rl,c_rr";
  for (const char* leg : {"fl", "fr", "rl", "rr"})
    for (const char* ax : {"x", "y", "z"}) f << ",f_" << leg << "_" << ax;
  // The wall-clock columns come last: without them, two runs at latency none or fixed give the same rows.
  f << ",delay_ms,iterations,status,accepted,mode,total_us,qp_us\n";
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
  };
  for (const auto& c : r.mpc) {
    f << num(c.t);
    for (int i = 0; i < 12; ++i) f << ',' << num(c.x0[i]);
    f << ',' << num(c.command.vx) << ',' << num(c.command.vy) << ',' << num(c.command.wz) << ',' << num(c.command.z)
      << ',' << num(c.command.roll) << ',' << num(c.command.pitch);
    for (bool b : c.contact) f << ',' << (b ? 1 : 0);
    for (int i = 0; i < 12; ++i) f << ',' << num(c.u0[i]);
    f << ',' << num(1e3 * c.delay_s) << ',' << c.iterations << ',' << to_string(c.status) << ','
      << (c.accepted ? 1 : 0) << ',' << (c.mode == MpcMode::kMove ? "move" : "stand");
    f << ',' << num(c.total_us) << ',' << num(c.qp_us) << '\n';
  }
}

template <int N>
int run(const Args& a, const Scenario& sc) {
  const MpcEntry<N>* me = find_mpc<N>(a.mpc, a.np);
  if (!me) {
    std::string have;
    for (const auto& e : mpc_entries<N>())
      if (e.solver == a.mpc) have += (have.empty() ? "" : ", ") + std::to_string(e.np);
    if (have.empty())
      fail("no MPC solver '" + a.mpc + "' is compiled in (--list shows them" +
           (kAllSolvers ? ")" : "; configure with -DLEGQP_WALK_SET=paper or full for every solver)"));
    fail("MPC solver '" + a.mpc + "' is compiled at N = " + std::to_string(N) + " for --np " + have + " only, not " +
         std::to_string(a.np) + (kAllLevels ? "" : " (configure with -DLEGQP_WALK_SET=full for the registry's subset)"));
  }
  const WbcEntry* we = find_wbc(a.wbc, a.wbc_solver);
  if (!we)
    fail("no WBC solver '" + a.wbc_solver + "' for the " + a.wbc + " form (--list shows them" +
         (kAllWbc ? ")" : "; configure with -DLEGQP_WALK_SET=full for every dense solver in the WBC)"));
  const Gait* gait = find_gait(sc.gait);
  if (!gait) fail("unknown gait '" + sc.gait + "'");

  sim::Go2Plant plant(a.model);
  if (!plant.ok()) fail("cannot load the model: " + plant.error(), 1);
  const Vec<12> q_nominal = sim::stand_pose(0.30);
  const SrbdParams params = go2_srbd_params(q_nominal);
  LocomotionSettings ls;
  ls.wbc_warm = we->warm;
  ls.mpc_warm = me->warm;
  ls.stand_weights = a.stand_weights;
  ls.move_weights = a.move_weights;
  LocomotionController<MpcHandle<N>, WbcHandle> ctl(std::make_tuple(me->make(params)), std::make_tuple(we->make()), *gait, ls);
  ctl.set_model(params);

  sim::ClosedLoopOptions opt;
  opt.latency = a.latency;
  if (!a.quiet)
    opt.progress = [&](double t, double wall) {
      std::fprintf(stderr, "\rlegqp-walk: %6.1f / %.1f s simulated, %5.1fx real time", t, sc.duration(),
                   wall > 0.0 ? t / wall : 0.0);
      std::fflush(stderr);
    };
  std::ofstream record;
  if (!a.record.empty()) {
    record.open(a.record);
    if (!record) fail("cannot write the recording '" + a.record + "'", 1);
    // The QP the MPC just solved, with its time, status and first forces, so that legqp-replay can solve the
    // same sequence and compare.
    opt.on_mpc_cycle = [&](const sim::MpcCycleRecord& c) {
      nlohmann::json doc = io::ocp_qp_to_json(ctl.mpc().get().problem(), /*eliminate_x0=*/false);
      doc["t"] = c.t;
      doc["status"] = std::string(to_string(c.status));
      nlohmann::json u = nlohmann::json::array();
      for (int i = 0; i < kSrbdNu; ++i) u.push_back(ctl.mpc().first_forces()[i]);
      doc["u0"] = std::move(u);
      record << doc.dump() << '\n';
    };
  }
  std::ofstream record_wbc;
  if (!a.record_wbc.empty()) {
    record_wbc.open(a.record_wbc);
    if (!record_wbc) fail("cannot write the WBC recording '" + a.record_wbc + "'", 1);
    opt.on_wbc_cycle = [&](double t) {
      nlohmann::json doc = ctl.wbc().last_qp_json();
      doc["t"] = t;
      doc["status"] = std::string(to_string(ctl.last_wbc_info().status));
      record_wbc << doc.dump() << '\n';
    };
  }
  // Power on its own clock beside the run: RAPL (x86), else tegrastats (Jetson), else none (and why).
  namespace pw = legqp::tools::power;
  std::unique_ptr<pw::PowerSampler> sampler;
  std::string power_reason;
  {
    pw::RaplReader rapl;
    if (rapl.available()) {
      sampler = std::make_unique<pw::PowerSampler>(pw::PowerMeter(std::move(rapl)));
    } else {
      pw::TegrastatsReader tegra;
      if (tegra.available()) {
        sampler = std::make_unique<pw::PowerSampler>(std::move(tegra));
      } else {
        power_reason = rapl.reason() + "; " + tegra.reason();
      }
    }
    if (sampler && !sampler->start(0.1)) {
      power_reason = sampler->reason();
      sampler.reset();
    }
  }
  const sim::RunOutcome r = sim::run_scenario(plant, ctl, sc, opt);
  std::vector<pw::PowerSample> power;
  if (sampler) {
    sampler->stop();
    power = sampler->samples();
    if (power.empty()) power_reason = "the power source gave no sample during the run: " + sampler->reason();
  }
  if (!a.quiet) std::fputs("\n", stderr);
  if (!a.log.empty()) write_log(a.log, r);

  std::vector<double> mpc_us;
  int over = 0;
  for (const auto& c : r.mpc) {
    mpc_us.push_back(c.total_us);
    over += c.total_us > 1e4 ? 1 : 0;
  }
  const Stats ms = stats(mpc_us), ws = stats(r.wbc_us);
  nlohmann::ordered_json j;
  j["scenario"] = sc.name;
  j["mpc"] = a.mpc;
  j["horizon"] = N;
  j["np"] = a.np;
  j["wbc"] = a.wbc;
  j["wbc_solver"] = a.wbc_solver;
  j["latency"] = a.latency.name();
  j["stand_weights"] = a.stand_weights.w;
  j["move_weights"] = a.move_weights.w;
  j["fell"] = r.fell;
  j["fall_time"] = r.fell ? nlohmann::json(r.fall_time) : nlohmann::json(nullptr);
  j["fall_reason"] = std::string(to_string(r.fall_reason));
  j["sim_s"] = r.sim_s;
  j["wall_s"] = r.wall_s;
  j["rtf"] = r.wall_s > 0.0 ? r.sim_s / r.wall_s : 0.0;
  // "mpc" and "wbc" name the solver and the form, so the statistics are "mpc_stats" and "wbc_stats".
  j["mpc_stats"] = {{"solves", r.mpc.size()}, {"failures", r.mpc_failures}, {"inaccurate", r.mpc_inaccurate},
                    {"mean_us", ms.mean},
                    {"median_us", ms.median},   {"p90_us", ms.p90},            {"max_us", ms.max},
                    {"over_10ms", over}};
  j["wbc_stats"] = {{"cycles", r.wbc_us.size()}, {"failures", r.wbc_failures}, {"inaccurate", r.wbc_inaccurate},
                    {"mean_us", ws.mean},
                    {"median_us", ws.median},     {"p90_us", ws.p90},          {"max_us", ws.max}};
  // SFPW per solve (facts §6): (1 / cycle time) / power interpolated at the solve's time, for the MPC and the WBC.
  if (!power.empty()) {
    double mean_w = 0.0;
    for (const auto& p : power) mean_w += p.watts;
    mean_w /= static_cast<double>(power.size());
    auto sfpw_json = [&](const std::vector<double>& t_s, const std::vector<double>& total_us) -> nlohmann::json {
      std::vector<double> total_s(total_us.size());
      for (std::size_t i = 0; i < total_us.size(); ++i) total_s[i] = 1e-6 * total_us[i];
      std::string why;
      const auto st = pw::sfpw(power, t_s, total_s, why);
      if (!st) return {{"null_reason", why}};
      return {{"n", st->n},         {"dropped", st->dropped}, {"mean", st->mean}, {"median", st->median},
              {"q25", st->q25},     {"q75", st->q75},         {"min", st->min},   {"max", st->max}};
    };
    std::vector<double> mpc_t;
    for (const auto& c : r.mpc) mpc_t.push_back(c.wall_t);
    j["power"] = {{"samples", power.size()}, {"mean_w", mean_w}, {"sfpw_mpc", sfpw_json(mpc_t, mpc_us)},
                  {"sfpw_wbc", sfpw_json(r.wbc_wall_t, r.wbc_us)}};
  } else {
    // No counter could be read: no watt figure is estimated.
    j["power"] = nullptr;
    j["power_reason"] = power_reason;
  }
  j["tracking"] = {{"vx", r.tracking.vx}, {"vy", r.tracking.vy}, {"wz", r.tracking.wz},
                   {"z", r.tracking.z},   {"roll_deg", r.tracking.roll_deg}, {"pitch_deg", r.tracking.pitch_deg}};
  std::cout << j.dump() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse_args(argc, argv);
  if (a.list) {
    list_mpc<10>();
    list_mpc<20>();
    for (const auto& e : wbc_entries()) std::printf("wbc  %-8s %s\n", e.form.c_str(), e.solver.c_str());
    return 0;
  }
  if (a.scenario.empty()) fail("--scenario FILE is required (benchmarks/scenarios/ has trot.json and stand.json)");
  Scenario sc;
  std::string err;
  if (!legqp::tools::io::load_scenario(a.scenario, sc, err)) fail(err);
  Args b = a;
  if (b.model.empty()) b.model = LEGQP_DEFAULT_MODEL;
  return a.horizon == 10 ? run<10>(b, sc) : run<20>(b, sc);
}
