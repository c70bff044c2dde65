#pragma once
// Reader of the dense QP text format (../shared/data/maros/FORMAT.md) into a runtime-sized legqp::DenseQp.
// Rows with l == u become equality rows (A x = b), the others inequality rows; |value| >= 1e20 (kInfBound) is infinite.

#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "legqp/qp/dense_qp.hpp"

namespace legqp::io {

/// A dense QP of any size, as read from a file.
using DynamicDenseQp = DenseQp<Dynamic, Dynamic, Dynamic>;
using DynamicDenseSolution = DenseSolution<Dynamic, Dynamic, Dynamic>;

/// \brief Contents of a dense text file: the problem, its constant term and the reference objective.
struct DenseFile {
  std::string name;
  DynamicDenseQp qp;
  double constant = 0.0;   ///< r: add to 1/2 x'Px + q'x to compare with `objective`
  double objective = 0.0;  ///< published optimum (includes r)
  std::vector<int> eq_rows, in_rows;  ///< original row index of each equality / inequality row
};

namespace detail {
inline bool next_token(std::istream& in, std::string& tok) {
  while (in >> tok) {
    if (!tok.empty() && tok[0] == '#') {
      std::string rest;
      std::getline(in, rest);
      continue;
    }
    return true;
  }
  return false;
}
inline bool expect_keyword(std::istream& in, const char* kw, std::string& err) {
  std::string tok;
  if (!next_token(in, tok) || tok != kw) {
    err = std::string("expected keyword '") + kw + "'" + (tok.empty() ? "" : ", found '" + tok + "'");
    return false;
  }
  return true;
}
inline bool read_reals(std::istream& in, std::vector<double>& out, std::size_t n, const char* what, std::string& err) {
  out.resize(n);
  std::string tok;
  for (std::size_t i = 0; i < n; ++i) {
    if (!next_token(in, tok)) {
      err = std::string("file ends inside '") + what + "'";
      return false;
    }
    char* end = nullptr;
    out[i] = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') {
      err = std::string("bad number '") + tok + "' in '" + what + "'";
      return false;
    }
  }
  return true;
}
inline double to_inf(double v) { return v >= kInfBound ? kInf : (v <= -kInfBound ? -kInf : v); }
}  // namespace detail

/// Largest n (n + m) a dense file may declare: 2.5e7 coefficients, 200 MB for H and the rows once.
inline constexpr double kMaxDenseElements = 2.5e7;

/// Reads a dense text QP file; false with a message on any malformed content.
inline bool read_dense_file(const std::string& path, DenseFile& out, std::string& err) {
  std::ifstream in(path);
  if (!in) {
    err = "cannot open '" + path + "'";
    return false;
  }
  std::string tok;
  if (!detail::expect_keyword(in, "name", err) || !detail::next_token(in, out.name)) {
    if (err.empty()) err = "missing name";
    return false;
  }
  std::vector<double> v;
  if (!detail::expect_keyword(in, "n", err) || !detail::read_reals(in, v, 1, "n", err)) return false;
  const double nd = v[0];
  if (!detail::expect_keyword(in, "m", err) || !detail::read_reals(in, v, 1, "m", err)) return false;
  const double md = v[0];
  // Sizes are whole numbers, and small enough that the dense matrices (n x n and m x n, each copied a few times
  // by a solver) fit in memory: refused here, before anything is allocated.
  if (!(nd >= 1 && md >= 0 && nd == std::floor(nd) && md == std::floor(md) && nd <= 1e5 && md <= 1e5 &&
        nd * (nd + md) <= kMaxDenseElements)) {
    err = "implausible sizes n = " + std::to_string(nd) + ", m = " + std::to_string(md) +
          " (whole numbers with n >= 1, m >= 0 and n (n + m) <= " + std::to_string(std::int64_t(kMaxDenseElements)) +
          " are read)";
    return false;
  }
  const int n = static_cast<int>(nd), m = static_cast<int>(md);
  std::vector<double> P, q, r, A, l, u, lb, ub, obj;
  if (!detail::expect_keyword(in, "P", err) || !detail::read_reals(in, P, std::size_t(n) * n, "P", err)) return false;
  if (!detail::expect_keyword(in, "q", err) || !detail::read_reals(in, q, n, "q", err)) return false;
  if (!detail::expect_keyword(in, "r", err) || !detail::read_reals(in, r, 1, "r", err)) return false;
  if (!detail::expect_keyword(in, "A", err) || !detail::read_reals(in, A, std::size_t(m) * n, "A", err)) return false;
  if (!detail::expect_keyword(in, "l", err) || !detail::read_reals(in, l, m, "l", err)) return false;
  if (!detail::expect_keyword(in, "u", err) || !detail::read_reals(in, u, m, "u", err)) return false;
  if (!detail::expect_keyword(in, "lb", err) || !detail::read_reals(in, lb, n, "lb", err)) return false;
  if (!detail::expect_keyword(in, "ub", err) || !detail::read_reals(in, ub, n, "ub", err)) return false;
  if (!detail::expect_keyword(in, "objective", err) || !detail::read_reals(in, obj, 1, "objective", err)) return false;
  if (!detail::expect_keyword(in, "end", err)) return false;
  std::string extra;
  if (detail::next_token(in, extra)) {  // comments after 'end' are fine, content is not
    err = "unexpected content after 'end': '" + extra + "'";
    return false;
  }

  out.eq_rows.clear();
  out.in_rows.clear();
  for (int i = 0; i < m; ++i) (l[i] == u[i] ? out.eq_rows : out.in_rows).push_back(i);
  const int neq = static_cast<int>(out.eq_rows.size()), nin = static_cast<int>(out.in_rows.size());
  out.qp = DynamicDenseQp(n, neq, nin);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) out.qp.H(i, j) = P[std::size_t(i) * n + j];
  for (int j = 0; j < n; ++j) {
    out.qp.g[j] = q[j];
    out.qp.lb[j] = detail::to_inf(lb[j]);
    out.qp.ub[j] = detail::to_inf(ub[j]);
  }
  for (int e = 0; e < neq; ++e) {
    const int i = out.eq_rows[e];
    for (int j = 0; j < n; ++j) out.qp.A(e, j) = A[std::size_t(i) * n + j];
    out.qp.b[e] = l[i];
  }
  for (int c = 0; c < nin; ++c) {
    const int i = out.in_rows[c];
    for (int j = 0; j < n; ++j) out.qp.C(c, j) = A[std::size_t(i) * n + j];
    out.qp.lg[c] = detail::to_inf(l[i]);
    out.qp.ug[c] = detail::to_inf(u[i]);
  }
  out.constant = r[0];
  out.objective = obj[0];
  return true;
}

}  // namespace legqp::io
