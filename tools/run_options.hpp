#pragma once
/// \file run_options.hpp
/// \brief What a registry run is asked to do (`RunOptions`: the CLI options and benchmark rows) and what it
/// reports (`RunResult`); `detail::perturb_relative` is how `RunOptions::warm_perturb` changes a problem.

#include <Eigen/Core>
#include <string>

#include "legqp/core/solver.hpp"
#include "legqp/qp/kkt.hpp"

namespace legqp::tools {

/// \brief How a problem is run: what the CLI options and benchmark rows set.
struct RunOptions {
  bool warm = false;          ///< time warm-started solves of a perturbed problem (see `PreparedSolve`)
  double warm_perturb = 1e-2; ///< relative perturbation of the warm problem (0 = re-solve the same problem)
  /// Cold solves of the perturbed problem (the one a warm run solves): the cold row beside a warm one.
  bool perturb_cold = false;
  int np = -1;                ///< condensing blocks for OCP problems: -1 or N sparse, 1..N-1 partial, 0 full
  double tol = 0.0;           ///< > 0: the solver's tolerances (all of them) set to this
  int max_iter = 0;           ///< > 0: the solver's iteration limit
  bool polish = false;        ///< ask for the solver's solution polishing (where it has one)
};

/// \brief Effort and accuracy of one run, as the CLI prints it and the benchmark tabulates it.
struct RunResult {
  std::string solver;
  Status status = Status::kNotRun;
  int iterations = 0;
  double objective = 0.0;   ///< objective of the returned point (dense files: the file's constant included)
  KktResidual kkt;          ///< `legqp::kkt_residual` on the original (uncondensed) problem that was solved
  int N = 0;                ///< horizon (0 for dense files)
  int np = 0;               ///< condensing blocks used (N: sparse, 0: fully condensed, dense files: 0)
  double condense_us = 0.0; ///< condense_vectors time inside one timed solve (median; 0 without condensing)
  double qp_solve_us = 0.0; ///< the solver's time inside one timed solve of a condensed run (median; 0 sparse)
  double expand_us = 0.0;   ///< expansion time inside one timed solve (median; 0 without condensing)
  Status warm_start_from = Status::kNotRun;  ///< status of the cold solve the warm start comes from
};

namespace detail {

/// Perturbs v componentwise by a relative amount with alternating signs, so that no direction is favoured.
template <class V>
void perturb_relative(V& v, double delta) {
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] *= 1.0 + (i % 2 == 0 ? delta : -delta);
}

}  // namespace detail

}  // namespace legqp::tools
