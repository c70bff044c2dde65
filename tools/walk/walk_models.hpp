#pragma once
/// \file walk_models.hpp
/// \brief The runtime pairing of an MPC and a WBC for `legqp-walk` and the closed-loop benchmark.
///
/// A downstream controller picks both at compile time: `LocomotionController<ConvexMpc<10, 10, RiccatiIpm>,
/// ReducedTsid<GoldfarbIdnani>>`. The tool instead compiles each MPC configuration and each WBC configuration
/// once, behind one virtual interface each (`AnyMpc<N>`, `AnyWbc`), and pairs them at run time, so that its build
/// cost adds over the MPC and WBC choices instead of multiplying. The solvers' own `solve()` stays free of
/// virtual calls; the one indirection per cycle sits above it, as in the solver registry.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "io/dense_json.hpp"
#include "legqp/locomotion/controller.hpp"
#include "legqp/mpc/convex_mpc.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/robot/go2.hpp"
#include "legqp/wbc/tsid_common.hpp"

namespace legqp::tools::walk {

/// \brief One compiled MPC configuration, type-erased: `ConvexMpc<N, Np, Solver>` behind virtual calls.
template <int N>
class AnyMpc {
 public:
  static constexpr int horizon = N;
  virtual ~AnyMpc() = default;
  virtual SolveInfo solve(const MpcInput<N>& in, WarmStart ws) noexcept = 0;
  /// Solves a given (recorded) sparse problem with this configuration's condensing and solver.
  virtual SolveInfo solve_problem(const OcpQp<MpcLayout<N>>& qp, WarmStart ws) noexcept = 0;
  [[nodiscard]] virtual const Vec<kSrbdNu>& first_forces() const noexcept = 0;
  [[nodiscard]] virtual const Vec<kSrbdNx>& predicted_state(int k) const noexcept = 0;
  [[nodiscard]] virtual const Vec<kSrbdNu>& predicted_forces(int k) const noexcept = 0;
  [[nodiscard]] virtual SrbdMpcBuilder<N>& builder() noexcept = 0;
  /// The sparse problem of the last cycle and its expanded solution (accuracy, recording).
  [[nodiscard]] virtual const OcpQp<MpcLayout<N>>& problem() const noexcept = 0;
  [[nodiscard]] virtual const OcpSolution<MpcLayout<N>>& solution() const noexcept = 0;
  /// Phase times of the last cycle [us].
  [[nodiscard]] virtual double build_us() const noexcept = 0;
  [[nodiscard]] virtual double condense_us() const noexcept = 0;
  [[nodiscard]] virtual double solve_us() const noexcept = 0;
  [[nodiscard]] virtual double expand_us() const noexcept = 0;
};

/// \brief `AnyMpc<N>` over one static type.
template <int N, int Np, template <class> class Solver>
class MpcModel final : public AnyMpc<N> {
 public:
  using Static = ConvexMpc<N, Np, Solver>;
  MpcModel(const SrbdParams& params, const typename Static::Settings& settings)
      : mpc_(params, MpcWeights::move(), settings) {}
  SolveInfo solve(const MpcInput<N>& in, WarmStart ws) noexcept override { return mpc_.solve(in, ws); }
  SolveInfo solve_problem(const OcpQp<MpcLayout<N>>& qp, WarmStart ws) noexcept override {
    return mpc_.solve_problem(qp, ws);
  }
  const Vec<kSrbdNu>& first_forces() const noexcept override { return mpc_.first_forces(); }
  const Vec<kSrbdNx>& predicted_state(int k) const noexcept override { return mpc_.predicted_state(k); }
  const Vec<kSrbdNu>& predicted_forces(int k) const noexcept override { return mpc_.predicted_forces(k); }
  SrbdMpcBuilder<N>& builder() noexcept override { return mpc_.builder(); }
  const OcpQp<MpcLayout<N>>& problem() const noexcept override { return mpc_.problem(); }
  const OcpSolution<MpcLayout<N>>& solution() const noexcept override { return mpc_.solution(); }
  double build_us() const noexcept override { return mpc_.build_us(); }
  double condense_us() const noexcept override { return mpc_.condense_us(); }
  double solve_us() const noexcept override { return mpc_.solve_us(); }
  double expand_us() const noexcept override { return mpc_.expand_us(); }

 private:
  Static mpc_;
};

/// \brief A value type over `AnyMpc<N>` that meets `LocomotionMpc` (the controller holds it by value).
template <int N>
class MpcHandle {
 public:
  static constexpr int horizon = N;
  explicit MpcHandle(std::unique_ptr<AnyMpc<N>> p) : p_(std::move(p)) {}
  SolveInfo solve(const MpcInput<N>& in, WarmStart ws) noexcept { return p_->solve(in, ws); }
  [[nodiscard]] const Vec<kSrbdNu>& first_forces() const noexcept { return p_->first_forces(); }
  [[nodiscard]] const Vec<kSrbdNx>& predicted_state(int k) const noexcept { return p_->predicted_state(k); }
  [[nodiscard]] const Vec<kSrbdNu>& predicted_forces(int k) const noexcept { return p_->predicted_forces(k); }
  [[nodiscard]] SrbdMpcBuilder<N>& builder() noexcept { return p_->builder(); }
  [[nodiscard]] const AnyMpc<N>& get() const noexcept { return *p_; }
  [[nodiscard]] double solve_us() const noexcept { return p_->solve_us(); }

 private:
  std::unique_ptr<AnyMpc<N>> p_;
};

/// \brief One compiled WBC configuration (form and solver), type-erased.
class AnyWbc {
 public:
  using Dyn = FloatingBaseDynamics<Go2>;
  using Input = WbcInput<Go2>;
  using Output = WbcOutput<Go2>;
  virtual ~AnyWbc() = default;
  virtual const Output& step(const Input& in, WarmStart ws) noexcept = 0;
  /// The QP of the last step (dense QP JSON, tools/io/dense_json.hpp) with its solution `x`: for recording.
  [[nodiscard]] virtual nlohmann::json last_qp_json() const = 0;
};

/// \brief `AnyWbc` over one static type (`ReducedTsid<S>` or `FullTsid<S>`).
template <class Tsid>
class WbcModel final : public AnyWbc {
 public:
  WbcModel(const WbcSettings& s, const typename Tsid::SolverSettings& solver) : tsid_(s, solver) {}
  const Output& step(const Input& in, WarmStart ws) noexcept override { return tsid_.step(in, ws); }
  nlohmann::json last_qp_json() const override {
    nlohmann::json doc = legqp::io::dense_qp_to_json(tsid_.qp());
    doc["x"] = legqp::io::detail::vector_json(tsid_.solution().x);
    return doc;
  }

 private:
  Tsid tsid_;
};

/// \brief A value type over `AnyWbc` that meets `LocomotionWbc`.
class WbcHandle {
 public:
  using Dyn = AnyWbc::Dyn;
  using Input = AnyWbc::Input;
  using Output = AnyWbc::Output;
  explicit WbcHandle(std::unique_ptr<AnyWbc> p) : p_(std::move(p)) {}
  const Output& step(const Input& in, WarmStart ws) noexcept { return p_->step(in, ws); }
  [[nodiscard]] nlohmann::json last_qp_json() const { return p_->last_qp_json(); }

 private:
  std::unique_ptr<AnyWbc> p_;
};

/// \brief A named MPC configuration of horizon N compiled into the tool.
template <int N>
struct MpcEntry {
  std::string solver;  ///< legqp-solve's name: "ipm:speed_abs", "admm", "dual-active-set", ...
  int np = N;          ///< condensing blocks (N sparse, 0 dense)
  /// How a cycle's solve starts from the previous one: cold for the interior-point solvers (as HPIPM ran in
  /// the paper: acados zeroes its primal before every call), primal-dual for the others (OSQP's x, y; DAQP's
  /// and qpOASES's working set).
  WarmStart warm = WarmStart::kPrimalDual;
  std::function<std::unique_ptr<AnyMpc<N>>(const SrbdParams&)> make;
};

/// \brief A named WBC configuration compiled into the tool.
struct WbcEntry {
  std::string form;    ///< "reduced" or "full"
  std::string solver;  ///< a dense solver name of legqp-solve
  /// The paper's warm-start use of this solver in the WBC (eiquadprog: always cold).
  bool warm = false;
  std::function<std::unique_ptr<AnyWbc>()> make;
};

/// The tables (walk_*.cpp); `kAllSolvers` and `kAllLevels` (the CMake option LEGQP_WALK_SET) say which solvers
/// and condensing levels are compiled.
template <int N>
const std::vector<MpcEntry<N>>& mpc_entries();
const std::vector<WbcEntry>& wbc_entries();

/// The MPC entry of (solver, np) at horizon N, or null.
template <int N>
const MpcEntry<N>* find_mpc(const std::string& solver, int np) {
  for (const auto& e : mpc_entries<N>())
    if (e.solver == solver && e.np == np) return &e;
  return nullptr;
}
inline const WbcEntry* find_wbc(const std::string& form, const std::string& solver) {
  for (const auto& e : wbc_entries())
    if (e.form == form && e.solver == solver) return &e;
  return nullptr;
}

/// Parameters of the MPC's single rigid body from the robot model (go2.urdf, the plant's model): total mass,
/// and CoM and composite inertia at a stand pose. The paper's authors likewise use the URDF's total mass
/// (their URDF has no rotor links, 15.019 kg; ours has them, 16.087 kg, the same robot the plant simulates).
inline SrbdParams go2_srbd_params(const Vec<12>& q_stand) {
  FloatingBaseDynamics<Go2> dyn;
  dyn.update(Vec<3>::Zero(), Mat<3, 3>::Identity(), q_stand, FloatingBaseDynamics<Go2>::VecV::Zero());
  const CompositeInertia ci = dyn.composite_inertia();
  SrbdParams p;
  p.mass = ci.mass;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.inertia_body[static_cast<std::size_t>(3 * r + c)] = ci.inertia(r, c);
  for (int i = 0; i < 3; ++i) p.com_offset[static_cast<std::size_t>(i)] = ci.com[i];
  return p;
}

}  // namespace legqp::tools::walk
