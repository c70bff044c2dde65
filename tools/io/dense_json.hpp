#pragma once
// A dense QP as one JSON document (docs/formats.md, "dense QP JSON"): for recording the whole-body controller's
// QPs of a closed-loop run one per line (legqp-walk --record-wbc) and reading them back. Fields: `format`
// ("legqp-dense-qp-1"), `nv`, `neq`, `nin`, `H` (nv x nv, rows), `g`, `A` (neq x nv), `b`, `C` (nin x nv), `lg`,
// `ug`, `lb`, `ub`; an infinite bound is written as +-kInfBound (1e20, the library's one limit for infinity)
// and read back as infinite.

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "dense_txt.hpp"  // DynamicDenseQp
#include "ocp_json_write.hpp"

namespace legqp::io {

inline constexpr const char* kDenseJsonFormat = "legqp-dense-qp-1";

/// The problem as one JSON document.
template <int NV, int NEQ, int NIN>
nlohmann::json dense_qp_to_json(const DenseQp<NV, NEQ, NIN>& qp) {
  nlohmann::json doc = nlohmann::json::object();
  doc["format"] = kDenseJsonFormat;
  doc["nv"] = qp.nv();
  doc["neq"] = qp.neq();
  doc["nin"] = qp.nin();
  doc["H"] = detail::matrix_json(qp.H);
  doc["g"] = detail::vector_json(qp.g);
  doc["A"] = detail::matrix_json(qp.A);
  doc["b"] = detail::vector_json(qp.b);
  doc["C"] = detail::matrix_json(qp.C);
  doc["lg"] = detail::bound_json(qp.lg);
  doc["ug"] = detail::bound_json(qp.ug);
  doc["lb"] = detail::bound_json(qp.lb);
  doc["ub"] = detail::bound_json(qp.ub);
  return doc;
}

namespace detail {
// Reads a vector of n finite numbers (bounds: +-kInfBound and beyond are infinite).
inline bool dense_json_vector(const nlohmann::json& doc, const char* key, int n, bool bound, Eigen::VectorXd& out,
                              std::string& err) {
  if (!doc.contains(key) || !doc.at(key).is_array() || static_cast<int>(doc.at(key).size()) != n) {
    err = std::string("'") + key + "' must be an array of " + std::to_string(n) + " numbers";
    return false;
  }
  out.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto& v = doc.at(key)[static_cast<std::size_t>(i)];
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      err = std::string("'") + key + "'[" + std::to_string(i) + "] is not a finite number";
      return false;
    }
    const double x = v.get<double>();
    out[i] = bound ? (x >= kInfBound ? kInf : (x <= -kInfBound ? -kInf : x)) : x;
  }
  return true;
}
inline bool dense_json_matrix(const nlohmann::json& doc, const char* key, int rows, int cols, Eigen::MatrixXd& out,
                              std::string& err) {
  const bool empty_ok = rows == 0 || cols == 0;
  if (!doc.contains(key) || !doc.at(key).is_array() ||
      static_cast<int>(doc.at(key).size()) != (empty_ok ? static_cast<int>(doc.at(key).size()) : rows)) {
    err = std::string("'") + key + "' must be an array of " + std::to_string(rows) + " rows";
    return false;
  }
  out.setZero(rows, cols);
  if (empty_ok) return true;
  for (int i = 0; i < rows; ++i) {
    const auto& row = doc.at(key)[static_cast<std::size_t>(i)];
    if (!row.is_array() || static_cast<int>(row.size()) != cols) {
      err = std::string("'") + key + "' row " + std::to_string(i) + " must hold " + std::to_string(cols) + " numbers";
      return false;
    }
    for (int j = 0; j < cols; ++j) {
      const auto& v = row[static_cast<std::size_t>(j)];
      if (!v.is_number() || !std::isfinite(v.get<double>())) {
        err = std::string("'") + key + "'(" + std::to_string(i) + ", " + std::to_string(j) + ") is not a finite number";
        return false;
      }
      out(i, j) = v.get<double>();
    }
  }
  return true;
}
}  // namespace detail

/// Reads a document of `dense_qp_to_json`; false with a message naming the field on anything malformed. Sizes
/// above 100000 are refused before anything is allocated.
inline bool load_dense_qp_json(const nlohmann::json& doc, DynamicDenseQp& qp, std::string& err) {
  if (!doc.is_object() || doc.value("format", std::string()) != kDenseJsonFormat) {
    err = std::string("not a dense QP document (\"format\": \"") + kDenseJsonFormat + "\" expected)";
    return false;
  }
  int n[3] = {0, 0, 0};
  const char* keys[3] = {"nv", "neq", "nin"};
  for (int i = 0; i < 3; ++i) {
    if (!doc.contains(keys[i]) || !doc.at(keys[i]).is_number_integer() || doc.at(keys[i]).get<long long>() < 0 ||
        doc.at(keys[i]).get<long long>() > 100000) {
      err = std::string("'") + keys[i] + "' must be an integer in 0..100000";
      return false;
    }
    n[i] = static_cast<int>(doc.at(keys[i]).get<long long>());
  }
  Eigen::MatrixXd H, A, C;
  Eigen::VectorXd g, b, lg, ug, lb, ub;
  if (!detail::dense_json_matrix(doc, "H", n[0], n[0], H, err) || !detail::dense_json_vector(doc, "g", n[0], false, g, err) ||
      !detail::dense_json_matrix(doc, "A", n[1], n[0], A, err) || !detail::dense_json_vector(doc, "b", n[1], false, b, err) ||
      !detail::dense_json_matrix(doc, "C", n[2], n[0], C, err) || !detail::dense_json_vector(doc, "lg", n[2], true, lg, err) ||
      !detail::dense_json_vector(doc, "ug", n[2], true, ug, err) || !detail::dense_json_vector(doc, "lb", n[0], true, lb, err) ||
      !detail::dense_json_vector(doc, "ub", n[0], true, ub, err))
    return false;
  qp = DynamicDenseQp(n[0], n[1], n[2]);
  qp.H = H;
  qp.g = g;
  qp.A = A;
  qp.b = b;
  qp.C = C;
  qp.lg = lg;
  qp.ug = ug;
  qp.lb = lb;
  qp.ub = ub;
  return true;
}

}  // namespace legqp::io
