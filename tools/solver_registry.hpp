#pragma once
/// \file solver_registry.hpp
/// \brief The runtime solver table of the CLI and the benchmarks: name -> a statically instantiated solver.
///
/// This is the only runtime dispatch in legqp, and it sits on top of the static types: every entry is a
/// solver template instantiated for each compiled problem type (`CompiledHorizons`, dense files), wrapped in
/// a `PreparedSolve` whose virtual calls happen outside the solver. The library itself never includes this.
///
/// The entries are instantiated in the translation units of library `legqp_solver_registry`: `registry_ocp.cpp`,
/// `registry_dense.cpp` and the condensed runs (`registry_partial_*.cpp`, `registry_full_n*.cpp`), so the heavy
/// templates compile once, in parallel, for the CLI and the benchmark.
/// Adding a solver: in the matching .cpp, include its header, specialise `OptionFields` for its Settings (if new,
/// in registry_options.hpp when two TUs need it), and add one `out.push_back(ocp_solver_entry<Template>(...))` (or
/// `dense_solver_entry`) line.
///
/// Condensing (`RunOptions::np`): an OCP entry made with `kWithCondensing` runs 1 <= Np < N through
/// `CondensedSolver` on `PartialCondensing` (levels in compiled_np.hpp, instantiated in registry_partial_*.cpp);
/// a dense entry made with `kWithCondensing` runs an OCP file at Np = 0 through `CondensedSolver` on
/// `FullCondensing`, the solver instantiated on the fixed-size condensed `DenseQp` (registry_full_n*.cpp), as
/// `ConvexMpc<N, 0, Solver>` runs it. Two entries of one name, one per
/// kind, are merged into one entry that takes both (`admm`: OcpAdmm, and DenseAdmm for Np = 0 and dense files).
///
/// The parts, one concept a file, all included here: run_options.hpp (`RunOptions`, `RunResult`),
/// prepared_solve.hpp (`PreparedSolve`, `SolverEntry`, `time_solves`), option_fields.hpp (`OptionFields`,
/// `apply_options`), ocp_prepared.hpp (`ocp_solver_entry`), dense_prepared.hpp (`dense_solver_entry`) and
/// sample_stats.hpp (`SampleStats`); the condensed runs are in condensed_prepared.hpp.

#include <string>
#include <string_view>
#include <vector>

#include "dense_prepared.hpp"
#include "ocp_prepared.hpp"
#include "option_fields.hpp"
#include "prepared_solve.hpp"
#include "run_options.hpp"
#include "sample_stats.hpp"

namespace legqp::tools {

/// Merges entries of the same name, one taking OCP and one taking dense problems, into one entry taking both:
/// dense files and --np 0 go to the dense part, other OCP runs to the OCP part.
inline void merge_entries_of_both_kinds(std::vector<SolverEntry>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t j = i + 1; j < v.size();) {
      SolverEntry &a = v[i], &b = v[j];
      if (a.name != b.name || a.takes_ocp == b.takes_ocp || a.takes_dense == b.takes_dense) {
        ++j;
        continue;
      }
      SolverEntry& ocp = a.takes_ocp ? a : b;
      SolverEntry& dense = a.takes_ocp ? b : a;
      PrepareFn prepare = [o = ocp.prepare, d = dense.prepare](const ProblemInstance& p, const RunOptions& opt,
                                                                std::string& err) {
        return p.is_dense() || opt.np == 0 ? d(p, opt, err) : o(p, opt, err);
      };
      a.description = ocp.description + "; dense QPs and --np 0: " + dense.description;
      a.takes_ocp = a.takes_dense = true;
      a.prepare = std::move(prepare);
      v.erase(v.begin() + static_cast<std::ptrdiff_t>(j));
    }
}

/// Appends the OCP solvers' entries (registry_ocp.cpp).
void add_ocp_solvers(std::vector<SolverEntry>& out);
/// Appends the dense solvers' entries (registry_dense.cpp).
void add_dense_solvers(std::vector<SolverEntry>& out);

/// Builds the table. Order is the order of --list and of the benchmark table.
inline std::vector<SolverEntry> make_registry() {
  std::vector<SolverEntry> registry;
  add_ocp_solvers(registry);
  add_dense_solvers(registry);
  merge_entries_of_both_kinds(registry);
  return registry;
}

/// The table, built once.
inline const std::vector<SolverEntry>& solver_registry() {
  static const std::vector<SolverEntry> registry = make_registry();
  return registry;
}

/// The entry of a name, or null.
inline const SolverEntry* find_solver(std::string_view name) {
  for (const auto& e : solver_registry())
    if (e.name == name) return &e;
  return nullptr;
}

/// Every registered name, comma-separated (for messages).
inline std::string solver_names() {
  std::string s;
  for (const auto& e : solver_registry()) s += (s.empty() ? "" : ", ") + e.name;
  return s;
}

}  // namespace legqp::tools
