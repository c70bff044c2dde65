// WBC entries: both TSID forms with every dense solver (Goldfarb-Idnani only in the `test` and `paper` sets), each
// compiled once for legqp-walk.
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "walk_entries.hpp"
#if LEGQP_WALK_ALL_WBC  // the `test` and `paper` sets compile Goldfarb-Idnani only
#include "legqp/solvers/dense/dense_admm.hpp"
#include "legqp/solvers/dense/dense_ipm.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#endif
#include "legqp/wbc/full_tsid.hpp"
#include "legqp/wbc/reduced_tsid.hpp"
#include "walk_models.hpp"

namespace legqp::tools::walk {

namespace {
template <template <template <class> class, class> class Form, template <class> class Solver, class Settings>
void add(std::vector<WbcEntry>& out, const char* form, const char* name, const Settings& s, bool warm) {
  WbcEntry e;
  e.form = form;
  e.solver = name;
  e.warm = warm;
  e.make = [s]() -> std::unique_ptr<AnyWbc> {
    return std::make_unique<WbcModel<Form<Solver, Go2>>>(WbcSettings{}, s);
  };
  out.push_back(std::move(e));
}

template <template <template <class> class, class> class Form>
void add_form(std::vector<WbcEntry>& out, const char* form) {
  // Warm starts as ARC-OPT used them (facts §4): eiquadprog always cold; the others warm while the contact
  // set is unchanged.
  add<Form, GoldfarbIdnani>(out, form, "goldfarb-idnani", GoldfarbIdnaniSettings{}, false);
#if LEGQP_WALK_ALL_WBC
  add<Form, DualActiveSet>(out, form, "dual-active-set", DualActiveSetSettings{}, true);
  add<Form, OnlineActiveSet>(out, form, "online-active-set:mpc", OnlineActiveSetSettings::mpc(), true);
  add<Form, ProxAlm>(out, form, "prox-alm", ProxAlmSettings{}, true);
  add<Form, DenseIpm>(out, form, "dense-ipm:balance", IpmSettings::for_mode(IpmMode::kBalance), true);
  add<Form, DenseAdmm>(out, form, "admm", AdmmSettings{}, true);
#endif
}

std::vector<WbcEntry> make_table() {
  std::vector<WbcEntry> out;
  add_form<ReducedTsid>(out, "reduced");
  add_form<FullTsid>(out, "full");
  return out;
}
}  // namespace

const std::vector<WbcEntry>& wbc_entries() {
  static const std::vector<WbcEntry> table = make_table();
  return table;
}

}  // namespace legqp::tools::walk
