#pragma once
/// \file registry_options.hpp
/// \brief `OptionFields` of the Settings types shared by OCP and dense entries (the IPMs, the ADMMs): one
/// definition for every registry TU.

#include <array>

#include "legqp/solvers/admm_settings.hpp"
#include "legqp/solvers/ipm_settings.hpp"
#include "option_fields.hpp"

namespace legqp::tools {

template <>
struct OptionFields<IpmSettings> {  // --tol: all four of HPIPM's residual tolerances
  static constexpr std::array tol{&IpmSettings::tol_stat, &IpmSettings::tol_eq, &IpmSettings::tol_ineq,
                                  &IpmSettings::tol_comp};
  static constexpr auto max_iter = &IpmSettings::max_iter;
};

template <>
struct OptionFields<AdmmSettings> {  // --tol: OSQP's eps_abs and eps_rel, and the contract's
  static constexpr std::array tol{&AdmmSettings::eps_abs, &AdmmSettings::eps_rel, &AdmmSettings::kkt_tol};
  static constexpr auto max_iter = &AdmmSettings::max_iter;
  static constexpr auto polish = &AdmmSettings::polish;
};

}  // namespace legqp::tools
