// The builder against the reference problems ../shared/data/ocp/qp_N{10,20}.json: rebuilt from the files' own
// model fields (15 kg, diagonal inertia, dt 0.03, no CoM offset), every block must agree with the stored one,
// and HPIPM's stored optimum must be a KKT point of the rebuilt problem.
//
// Known differences of the files' formulation, mapped here rather than hidden:
// - gravity state: the files hold g = -9.81 with A[11,12] = +dt; legqp holds g = +9.81 with A[11,12] = -dt, so
//   state 12 (and its multiplier) changes sign (T = diag(1, ..., 1, -1));
// - x_0 is eliminated in the files (b_0 = A x_0); legqp keeps it as data (stage 0 has 13 states);
// - the files keep the angular B columns of swing feet (their forces are boxed to zero); legqp zeroes them;
// - the files box f_x, f_y of a stance foot by fxy_max; legqp by f_max (= the files' fz_max here);
// - the files write fx + mu fz >= 0 as -fx - mu fz <= 0; legqp keeps the lower-sided row.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "io/ocp_json.hpp"
#include "legqp/mpc/srbd_mpc.hpp"
#include "legqp/qp/kkt.hpp"
#include "test_paths.hpp"

namespace {

using legqp::Mat;
using legqp::Vec;
using legqp::io::json;

Vec<13> gravity_flip(Vec<13> v) {
  v[12] = -v[12];
  return v;
}

template <class V>
void read_vec(const json& a, V& v) {
  for (int i = 0; i < static_cast<int>(v.size()); ++i) v[i] = a.at(static_cast<std::size_t>(i)).get<double>();
}

// Calls f(k, ours_k, file_k) for matching stages of two problems whose layouts have the same segments.
template <class F, class A, class B, std::size_t... S>
void zip_stages_impl(F& f, A& a, B& b, std::index_sequence<S...>) {
  using L = typename std::remove_const_t<A>::layout;
  (
      [&] {
        auto& sa = a.template seg<S>();
        auto& sb = b.template seg<S>();
        for (std::size_t j = 0; j < sa.size(); ++j) f(L::template offset<S>() + static_cast<int>(j), sa[j], sb[j]);
      }(),
      ...);
}
template <class F, class A, class B>
void zip_stages(F&& f, A& a, B& b) {
  using L = typename std::remove_const_t<A>::layout;
  zip_stages_impl(f, a, b, std::make_index_sequence<L::num_segments>{});
}

template <int N>
void check_against_file(const std::string& rel) {
  json doc;
  std::string err;
  ASSERT_TRUE(legqp::io::read_json_file(legqp::test::shared_path(rel), doc, err)) << err;
  using FileLayout = legqp::io::MpcFileLayout<N>;
  auto file = std::make_unique<legqp::OcpQp<FileLayout>>();
  auto file_sol = std::make_unique<legqp::OcpSolution<FileLayout>>();
  ASSERT_TRUE(legqp::io::load_ocp_qp(doc, *file, err)) << err;
  ASSERT_TRUE(legqp::io::load_ocp_solution(doc, "reference_balance_tight", *file_sol, err)) << err;
  ASSERT_EQ(doc.at("N").get<int>(), N);

  // The files' model, from their own fields.
  legqp::SrbdParams p;
  p.mass = doc.at("mass").get<double>();
  const auto& Id = doc.at("inertia_body_diag");
  p.inertia_body = {Id[0].get<double>(), 0, 0, 0, Id[1].get<double>(), 0, 0, 0, Id[2].get<double>()};
  p.com_offset = {0.0, 0.0, 0.0};
  p.mu = doc.at("mu").get<double>();
  p.f_min = doc.at("fz_min").get<double>();
  p.f_max = doc.at("fz_max").get<double>();
  p.dt = doc.at("dt").get<double>();
  p.gravity = -doc.at("gravity_state").get<double>();
  legqp::MpcWeights w;
  Vec<13> qd;
  read_vec(doc.at("Q_diag"), qd);
  for (int i = 0; i < 12; ++i) w.w[static_cast<std::size_t>(i)] = qd[i];
  w.w_gravity = qd[12];
  w.alpha = doc.at("R_diag_value").get<double>();

  legqp::MpcInput<N> in;
  read_vec(doc.at("x0"), in.x0);
  in.x0 = gravity_flip(in.x0);
  in.yaw = doc.at("yaw").get<double>();
  for (int k = 0; k <= N; ++k) {
    auto& xr = in.xref[static_cast<std::size_t>(k)];
    read_vec(doc.at("xref").at(static_cast<std::size_t>(k)), xr);
    xr = gravity_flip(xr);
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(N); ++k)
    for (std::size_t i = 0; i < 4; ++i) {
      in.contact[k][i] = doc.at("contact").at(k).at(i).get<int>() == 1;
      Vec<3> r;
      read_vec(doc.at("r_foot_world").at(k).at(i), r);  // lever arm from the reference CoM
      in.p_foot[k][i] = in.xref[k].template segment<3>(3) + r;
    }
  // Same input with every foot in stance: its angular B columns are the ones the files keep for swing feet.
  legqp::MpcInput<N> all_stance = in;
  for (auto& c : all_stance.contact) c = {true, true, true, true};

  using Builder = legqp::SrbdMpcBuilder<N>;
  const Builder builder(p, w);
  auto qp = std::make_unique<typename Builder::Problem>();
  auto qp_all = std::make_unique<typename Builder::Problem>();
  builder.build(in, *qp);
  builder.build(all_stance, *qp_all);
  ASSERT_EQ(legqp::validate(*qp), legqp::DataCheck::kValid);

  Mat<13, 13> T = Mat<13, 13>::Identity();
  T(12, 12) = -1.0;
  const double tol = 1e-12;
  int compared = 0;
  auto compare = [&](int k, const auto& st, const auto& fs) {
    using St = std::remove_cvref_t<decltype(st)>;
    using Fs = std::remove_cvref_t<decltype(fs)>;
    SCOPED_TRACE("stage " + std::to_string(k));
    if constexpr (Fs::nx > 0) {
      EXPECT_LT((st.Q - fs.Q).cwiseAbs().maxCoeff(), tol);
      EXPECT_LT((st.q - T * fs.q).cwiseAbs().maxCoeff(), tol);
    }
    if constexpr (St::nu > 0) {
      if constexpr (Fs::nx > 0) {
        EXPECT_LT((st.A - T * fs.A * T).cwiseAbs().maxCoeff(), tol);
        EXPECT_LT((st.b - T * fs.b).cwiseAbs().maxCoeff(), tol);
      } else {  // x_0 eliminated in the file: its b_0 is A x_0
        EXPECT_LT((st.A * qp->x0 + st.b - T * fs.b).cwiseAbs().maxCoeff(), 1e-12);
      }
      const Mat<13, 12> Bf = T * fs.B;
      const auto ku = static_cast<std::size_t>(k);
      for (int i = 0; i < 4; ++i) {
        const auto cols = Eigen::seqN(3 * i, 3);
        EXPECT_LT((st.B(Eigen::seqN(9, 3), cols) - Bf(Eigen::seqN(9, 3), cols)).cwiseAbs().maxCoeff(), tol);
        if (in.contact[ku][static_cast<std::size_t>(i)]) {
          EXPECT_LT((st.B(Eigen::all, cols) - Bf(Eigen::all, cols)).cwiseAbs().maxCoeff(), tol) << "leg " << i;
        } else {
          EXPECT_EQ(st.B(Eigen::seqN(6, 3), cols).cwiseAbs().maxCoeff(), 0.0);
        }
      }
      const auto& all = qp_all->stages;
      for_each_stage(
          [&](int j, const auto& sa) {
            if constexpr (std::remove_cvref_t<decltype(sa)>::nu > 0) {
              if (j == k) {
                EXPECT_LT((sa.B - Bf).cwiseAbs().maxCoeff(), tol);
              }
            }
          },
          all);
      EXPECT_LT((st.R - fs.R).cwiseAbs().maxCoeff(), tol);
      EXPECT_EQ(st.S.cwiseAbs().maxCoeff(), 0.0);
      EXPECT_EQ(st.r, fs.r);
      EXPECT_EQ(st.idxbu, fs.idxbu);
      for (int c = 0; c < 12; ++c) {
        if (c % 3 == 2 || fs.lbu[c] == fs.ubu[c]) {  // f_z, and every swing component (fixed to 0)
          EXPECT_EQ(st.lbu[c], fs.lbu[c]) << c;
          EXPECT_EQ(st.ubu[c], fs.ubu[c]) << c;
        } else {  // stance f_x, f_y: the files' fxy_max against legqp's f_max
          EXPECT_EQ(fs.ubu[c], doc.at("fxy_max").get<double>());
          EXPECT_EQ(st.ubu[c], p.f_max);
          EXPECT_EQ(st.lbu[c], -p.f_max);
        }
      }
      // Friction rows in the common form a'u <= c.
      EXPECT_EQ(st.C.cwiseAbs().maxCoeff(), 0.0);
      for (int r = 0; r < 16; ++r) {
        const bool upper = std::isfinite(st.ug[r]);
        ASSERT_NE(upper, std::isfinite(st.lg[r])) << "row " << r << " must be one-sided";
        const double sign = upper ? 1.0 : -1.0;
        const double bound = upper ? st.ug[r] : -st.lg[r];
        EXPECT_TRUE(std::isinf(fs.lg[r]) && std::isfinite(fs.ug[r]));
        EXPECT_LT((sign * st.D.row(r) - fs.D.row(r)).cwiseAbs().maxCoeff(), tol) << "row " << r;
        EXPECT_EQ(bound, fs.ug[r]);
      }
    }
    ++compared;
  };
  zip_stages(compare, qp->stages, file->stages);
  EXPECT_EQ(compared, N + 1);

  // HPIPM's optimum, mapped into legqp's variables, is a KKT point of the rebuilt problem.
  auto sol = std::make_unique<typename Builder::Solution>();
  auto map = [&](int, auto& s, const auto& fs) {
    using Ss = std::remove_cvref_t<decltype(s)>;
    using Fs = std::remove_cvref_t<decltype(fs)>;
    if constexpr (Fs::nx > 0) {
      s.x = T * fs.x;
    } else {
      s.x = qp->x0;
    }
    s.u = fs.u;
    if constexpr (Ss::nx_next > 0) s.pi = T * fs.pi;
    s.lam_lbu = fs.lam_lbu;
    s.lam_ubu = fs.lam_ubu;
    for (int r = 0; r < Ss::ng; ++r) {
      // Odd rows of each leg are lower-sided in legqp, upper-sided (negated) in the file.
      const bool lower = (r % 2) == 1;
      s.lam_lg[r] = lower ? fs.lam_ug[r] : 0.0;
      s.lam_ug[r] = lower ? 0.0 : fs.lam_ug[r];
    }
  };
  zip_stages(map, sol->stages, file_sol->stages);
  // A swing force is fixed (lbu = ubu = 0), so its box multiplier is whatever balances its gradient; the files'
  // value balances their nonzero swing B columns, legqp's must balance zero ones. Recompute it for those only.
  for_each_stage(
      [&](int, const auto& st, auto& s) {
        using St = std::remove_cvref_t<decltype(st)>;
        if constexpr (St::nu > 0) {
          const Vec<12> g = st.R * s.u + st.B.transpose() * s.pi + st.D.transpose() * (s.lam_ug - s.lam_lg);
          for (int c = 0; c < 12; ++c)
            if (st.lbu[c] == st.ubu[c]) {
              s.lam_ubu[c] = std::max(0.0, -g[c]);
              s.lam_lbu[c] = std::max(0.0, g[c]);
            }
        }
      },
      qp->stages, sol->stages);
  const auto res = legqp::kkt_residual(*qp, *sol);
  EXPECT_LT(res.stat, 1e-8);
  EXPECT_LT(res.eq, 1e-8);
  EXPECT_LT(res.ineq, 1e-8);
  EXPECT_LT(res.comp, 1e-8);
  // The tracking cost of eq. (1) (x_0 term included) is the file's.
  const double tracking = doc.at("solutions").at("reference_balance_tight").at("tracking_cost").get<double>();
  EXPECT_NEAR(builder.tracking_cost(*qp, *sol, in), tracking, 1e-8 * std::abs(tracking));
}

}  // namespace

TEST(SrbdMpcReference, RebuildsQpN10FromItsFields) { check_against_file<10>("data/ocp/qp_N10.json"); }
TEST(SrbdMpcReference, RebuildsQpN20FromItsFields) { check_against_file<20>("data/ocp/qp_N20.json"); }
