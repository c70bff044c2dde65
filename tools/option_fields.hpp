#pragma once
/// \file option_fields.hpp
/// \brief The generic solver options (--tol, --max-iter, --polish): `OptionFields` names the Settings fields
/// they set, `apply_options` sets them. The specialisations live beside the entries (registry_options.hpp and
/// the registry TUs).

#include <string>

#include "run_options.hpp"

namespace legqp::tools {

/// \brief Which Settings fields the generic options set: `tol` (every tolerance --tol sets), `max_iter`
/// (the iteration limit), and optionally `polish` (a bool). Specialise it for each new Settings type.
template <class Settings>
struct OptionFields;

/// Applies --tol, --max-iter and --polish to a solver's settings; false with a message when one does not apply.
template <class Settings>
bool apply_options(Settings& s, const RunOptions& o, const std::string& name, std::string& err) {
  using F = OptionFields<Settings>;
  if (o.tol > 0.0)
    for (auto field : F::tol) s.*field = o.tol;
  if (o.max_iter > 0) s.*F::max_iter = o.max_iter;
  if constexpr (requires { F::polish; }) {
    s.*F::polish = o.polish;
  } else if (o.polish) {
    err = "solver '" + name + "' has no polishing step (--polish)";
    return false;
  }
  return true;
}

}  // namespace legqp::tools
