#pragma once
// Reader of the stage-wise OCP QP JSON format (../shared/data/ocp/FORMAT.md) into legqp::OcpQp.
// Tool-side code (nlohmann-json); errors are reported as strings, never by exceptions escaping.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <fstream>
#include <string>

#include "legqp/qp/ocp_qp.hpp"

namespace legqp::io {

using nlohmann::json;

/// The layout of the reference files: x_0 eliminated (stage 0 has nx = 0), 13 states, 12 inputs all boxed,
/// 16 general rows per stage, terminal cost only.
template <int N>
using MpcFileLayout = UniformOcpLayout<N, 0, 13, 12, 12, 16>;

/// Parses a JSON file; on failure returns false with a message.
inline bool read_json_file(const std::string& path, json& out, std::string& err) {
  std::ifstream f(path);
  if (!f) {
    err = "cannot open '" + path + "'";
    return false;
  }
  try {
    out = json::parse(f);
  } catch (const std::exception& e) {
    err = "'" + path + "' is not valid JSON: " + e.what();
    return false;
  }
  return true;
}

/// The reference OCP format's marker of an absent side (../shared/data/ocp/FORMAT.md: "Infinite bounds are written
/// as +-1e9"): this reader turns a bound of that magnitude into +-infinity, and the writer writes +-infinity so.
/// Everywhere else, the library's one limit `kInfBound` (1e20) holds.
inline constexpr double kOcpFileInfinity = 1e9;

namespace detail {
inline bool get_number(const json& v, double& out) {
  if (!v.is_number()) return false;
  out = v.get<double>();
  return true;
}

template <class M>
bool read_matrix(const json& j, const char* name, M& m, std::string& err) {
  const int rows = static_cast<int>(m.rows()), cols = static_cast<int>(m.cols());
  if (!j.contains(name)) {
    err = std::string("missing field '") + name + "'";
    return false;
  }
  const json& a = j.at(name);
  if (!a.is_array()) {
    err = std::string("field '") + name + "' is not an array";
    return false;
  }
  if (rows == 0 || cols == 0) {
    // Zero-size blocks are written as [] or as rows of empty lists.
    for (const auto& row : a)
      if (!row.is_array() || !row.empty()) {
        err = std::string("field '") + name + "' should be empty";
        return false;
      }
    if (rows == 0 && !a.empty()) {
      err = std::string("field '") + name + "' should have 0 rows";
      return false;
    }
    if (cols == 0 && rows > 0 && static_cast<int>(a.size()) != rows && !a.empty()) {
      err = std::string("field '") + name + "' has the wrong number of rows";
      return false;
    }
    return true;
  }
  if (static_cast<int>(a.size()) != rows) {
    err = std::string("field '") + name + "' has " + std::to_string(a.size()) + " rows, expected " +
          std::to_string(rows);
    return false;
  }
  for (int i = 0; i < rows; ++i) {
    if (!a[i].is_array() || static_cast<int>(a[i].size()) != cols) {
      err = std::string("field '") + name + "' row " + std::to_string(i) + " does not have " + std::to_string(cols) +
            " columns";
      return false;
    }
    for (int c = 0; c < cols; ++c)
      if (!get_number(a[i][c], m(i, c))) {
        err = std::string("field '") + name + "' has a non-number";
        return false;
      }
  }
  return true;
}

template <class V>
bool read_vector(const json& j, const char* name, V& v, std::string& err) {
  const int n = static_cast<int>(v.size());
  if (!j.contains(name) || !j.at(name).is_array()) {
    err = std::string("missing or non-array field '") + name + "'";
    return false;
  }
  const json& a = j.at(name);
  if (static_cast<int>(a.size()) != n) {
    err = std::string("field '") + name + "' has " + std::to_string(a.size()) + " entries, expected " +
          std::to_string(n);
    return false;
  }
  for (int i = 0; i < n; ++i)
    if (!get_number(a[i], v[i])) {
      err = std::string("field '") + name + "' has a non-number";
      return false;
    }
  return true;
}

template <std::size_t M>
bool read_indices(const json& j, const char* name, std::array<int, M>& idx, int limit, std::string& err) {
  if (!j.contains(name) || !j.at(name).is_array() || j.at(name).size() != M) {
    err = std::string("field '") + name + "' missing or of the wrong length";
    return false;
  }
  for (std::size_t i = 0; i < M; ++i) {
    const json& v = j.at(name)[i];
    // Read as 64 bits: an entry of 2^32 must not wrap into range.
    if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || v.get<std::int64_t>() >= limit) {
      err = std::string("field '") + name + "' has an index out of range";
      return false;
    }
    idx[i] = v.get<int>();
  }
  return true;
}

// Masked sides become +-infinity.
template <class V>
bool apply_mask(const json& j, const char* name, V& v, double inf_value, std::string& err) {
  if (!j.contains(name)) return true;  // no mask: every side is real
  const json& m = j.at(name);
  if (!m.is_array() || static_cast<int>(m.size()) != static_cast<int>(v.size())) {
    err = std::string("mask '") + name + "' has the wrong length";
    return false;
  }
  for (int i = 0; i < static_cast<int>(v.size()); ++i)
    if (m[i].is_number() && m[i].get<double>() == 0.0) v[i] = inf_value;
  return true;
}

template <class V>
void mark_infinite(V& lo, V& hi) {
  for (int i = 0; i < static_cast<int>(lo.size()); ++i) {
    if (lo[i] <= -kOcpFileInfinity) lo[i] = -kInf;
    if (hi[i] >= kOcpFileInfinity) hi[i] = kInf;
  }
}
}  // namespace detail

/// Loads the problem of a parsed file into `qp`; the file's sizes must match the layout stage by stage.
template <class Layout>
bool load_ocp_qp(const json& doc, OcpQp<Layout>& qp, std::string& err) {
  if (!doc.is_object() || !doc.contains("stages") || !doc.at("stages").is_array()) {
    err = "not an OCP QP file: no 'stages' array";
    return false;
  }
  const json& stages = doc.at("stages");
  if (static_cast<int>(stages.size()) != Layout::num_stages) {
    err = "the file has " + std::to_string(stages.size()) + " stages; this build expects " +
          std::to_string(Layout::num_stages);
    return false;
  }
  bool ok = true;
  for_each_stage(
      [&](int k, auto& st) {
        if (!ok) return;
        using St = std::remove_reference_t<decltype(st)>;
        const json& s = stages[k];
        auto dim = [&](const char* name, int expected) {
          if (!s.contains(name) || !s.at(name).is_number_integer() || s.at(name).get<std::int64_t>() != expected) {
            err = "stage " + std::to_string(k) + ": '" + name + "' is not " + std::to_string(expected) +
                  " (sizes are compiled in)";
            return false;
          }
          return true;
        };
        ok = dim("nx", St::nx) && dim("nu", St::nu) && dim("nbu", St::nbu) && dim("nbx", St::nbx) && dim("ng", St::ng);
        if (!ok) return;
        std::string e;
        ok = detail::read_matrix(s, "Q", st.Q, e) && detail::read_matrix(s, "R", st.R, e) &&
             detail::read_matrix(s, "S", st.S, e) && detail::read_vector(s, "q", st.q, e) &&
             detail::read_vector(s, "r", st.r, e) && detail::read_indices(s, "idxbu", st.idxbu, St::nu, e) &&
             detail::read_vector(s, "lbu", st.lbu, e) && detail::read_vector(s, "ubu", st.ubu, e) &&
             detail::read_indices(s, "idxbx", st.idxbx, St::nx, e) && detail::read_vector(s, "lbx", st.lbx, e) &&
             detail::read_vector(s, "ubx", st.ubx, e) && detail::read_matrix(s, "C", st.C, e) &&
             detail::read_matrix(s, "D", st.D, e) && detail::read_vector(s, "lg", st.lg, e) &&
             detail::read_vector(s, "ug", st.ug, e) && detail::apply_mask(s, "lg_mask", st.lg, -kInf, e) &&
             detail::apply_mask(s, "ug_mask", st.ug, kInf, e);
        if (ok && St::nx_next > 0)
          ok = detail::read_matrix(s, "A", st.A, e) && detail::read_matrix(s, "B", st.B, e) &&
               detail::read_vector(s, "b", st.b, e);
        if (!ok) {
          err = "stage " + std::to_string(k) + ": " + e;
          return;
        }
        detail::mark_infinite(st.lbu, st.ubu);
        detail::mark_infinite(st.lbx, st.ubx);
        detail::mark_infinite(st.lg, st.ug);
      },
      qp.stages);
  if (ok && OcpQp<Layout>::nx0 > 0) {
    std::string e;
    ok = detail::read_vector(doc, "x0", qp.x0, e);
    if (!ok) err = e;
  }
  return ok;
}

/// Loads one of the file's reference solutions (`reference_balance_tight`, ...) into `sol`.
template <class Layout>
bool load_ocp_solution(const json& doc, const std::string& which, OcpSolution<Layout>& sol, std::string& err) {
  if (!doc.contains("solutions") || !doc.at("solutions").contains(which)) {
    err = "no solution '" + which + "'";
    return false;
  }
  const json& s = doc.at("solutions").at(which);
  bool ok = true;
  for_each_stage(
      [&](int k, auto& ss) {
        if (!ok) return;
        using Ss = std::remove_reference_t<decltype(ss)>;
        std::string e;
        auto row = [&](const char* name, auto& v) {
          if (v.size() == 0) return true;
          if (!s.contains(name) || !s.at(name).is_array() || static_cast<int>(s.at(name).size()) <= k) {
            e = std::string("'") + name + "' too short";
            return false;
          }
          json tmp = json::object();
          tmp["v"] = s.at(name)[k];
          return detail::read_vector(tmp, "v", v, e);
        };
        ok = row("u", ss.u) && row("x", ss.x) && row("lam_lbu", ss.lam_lbu) && row("lam_ubu", ss.lam_ubu) &&
             row("lam_lg", ss.lam_lg) && row("lam_ug", ss.lam_ug);
        if (ok && Ss::nx_next > 0) ok = row("pi", ss.pi);
        if (!ok) err = "solution stage " + std::to_string(k) + ": " + e;
      },
      sol.stages);
  return ok;
}

/// The objective value of a stored solution (`obj_qp`), or NaN when absent.
inline double stored_objective(const json& doc, const std::string& which) {
  try {
    return doc.at("solutions").at(which).at("obj_qp").get<double>();
  } catch (...) {
    return std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace legqp::io
