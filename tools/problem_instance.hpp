#pragma once
/// \file problem_instance.hpp
/// \brief A problem file loaded into the statically sized type of its horizon, for the CLI and benchmarks.
///
/// legqp's problem types carry their sizes as template parameters, so a file can only be loaded into a type
/// compiled in advance. The tools compile the reference MPC layout `io::MpcFileLayout<N>` for the horizons
/// in `CompiledHorizons`; a file of another horizon is refused with a message. Dense files have runtime sizes.

#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

#include "io/dense_txt.hpp"
#include "io/ocp_json.hpp"

namespace legqp::tools {

/// \brief A compile-time list of horizons.
template <int... Ns>
struct HorizonList {
  /// "10, 20": for messages.
  static std::string names() {
    std::string s;
    ((s += (s.empty() ? "" : ", ") + std::to_string(Ns)), ...);
    return s;
  }
  static constexpr bool contains(int n) noexcept { return ((n == Ns) || ...); }
};

/// Horizons the tools are compiled for: those of the reference files in ../shared/data/ocp.
using CompiledHorizons = HorizonList<10, 20>;

/// The OCP QP type of a reference file with horizon N.
template <int N>
using FileOcpQp = OcpQp<io::MpcFileLayout<N>>;

namespace detail {
template <class List>
struct OcpVariant;
template <int... Ns>
struct OcpVariant<HorizonList<Ns...>> {
  // Problems are large (about 200 KB at N = 20): held on the heap, shared by the runs that use them.
  using type = std::variant<std::monostate, std::shared_ptr<const FileOcpQp<Ns>>...,
                            std::shared_ptr<const io::DenseFile>>;
};
}  // namespace detail

/// \brief One loaded problem: an OCP QP of a compiled horizon, or a dense QP.
struct ProblemInstance {
  std::string path;  ///< file it came from
  std::string name;  ///< short name for tables ("qp_N10")
  int N = 0;         ///< horizon (OCP) or 0 (dense)
  typename detail::OcpVariant<CompiledHorizons>::type data;

  [[nodiscard]] bool is_ocp() const noexcept { return N > 0; }
  [[nodiscard]] bool is_dense() const noexcept {
    return std::holds_alternative<std::shared_ptr<const io::DenseFile>>(data);
  }
};

/// Calls `f(std::integral_constant<int, N>{})` for the N of the list equal to n; false when there is none.
template <class F, int... Ns>
bool with_horizon(int n, F&& f, HorizonList<Ns...>) {
  return ((n == Ns ? (f(std::integral_constant<int, Ns>{}), true) : false) || ...);
}

/// with_horizon over `CompiledHorizons`.
template <class F>
bool with_horizon(int n, F&& f) {
  return with_horizon(n, std::forward<F>(f), CompiledHorizons{});
}

/// Base name of a path without folder and extension.
inline std::string stem_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  std::string s = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = s.find_last_of('.');
  return dot == std::string::npos ? s : s.substr(0, dot);
}

/// Loads an OCP QP JSON file (../shared/data/ocp/FORMAT.md); false with a message on any problem.
inline bool load_ocp_instance(const std::string& path, ProblemInstance& out, std::string& err) {
  io::json doc;
  if (!io::read_json_file(path, doc, err)) return false;
  if (!doc.is_object() || !doc.contains("stages") || !doc.at("stages").is_array() || doc.at("stages").empty()) {
    err = "'" + path + "' is not an OCP QP file: no 'stages' array";
    return false;
  }
  const int n = static_cast<int>(doc.at("stages").size()) - 1;
  if (doc.contains("N") && (!doc.at("N").is_number_integer() || doc.at("N").get<std::int64_t>() != n)) {
    err = "'" + path + "': field 'N' disagrees with the " + std::to_string(n + 1) + " stages";
    return false;
  }
  if (!CompiledHorizons::contains(n)) {
    err = "'" + path + "': horizon N = " + std::to_string(n) +
          " is not compiled in (sizes are template parameters; this build has N = " + CompiledHorizons::names() + ")";
    return false;
  }
  bool ok = false;
  with_horizon(n, [&](auto h) {
    auto qp = std::make_shared<FileOcpQp<decltype(h)::value>>();
    std::string e;
    ok = io::load_ocp_qp(doc, *qp, e);
    if (!ok) {
      err = "'" + path + "': " + e;
      return;
    }
    out.data = std::shared_ptr<const FileOcpQp<decltype(h)::value>>(std::move(qp));
  });
  if (!ok) return false;
  out.path = path;
  out.name = stem_of(path);
  out.N = n;
  return true;
}

/// Loads a dense text QP file (../shared/data/maros/FORMAT.md); false with a message on any problem.
inline bool load_dense_instance(const std::string& path, ProblemInstance& out, std::string& err) {
  auto file = std::make_shared<io::DenseFile>();
  std::string e;
  if (!io::read_dense_file(path, *file, e)) {
    err = e.find(path) != std::string::npos ? e : "'" + path + "': " + e;
    return false;
  }
  out.path = path;
  out.name = file->name.empty() ? stem_of(path) : file->name;
  out.N = 0;
  out.data = std::shared_ptr<const io::DenseFile>(std::move(file));
  return true;
}

}  // namespace legqp::tools
