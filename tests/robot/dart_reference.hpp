#pragma once
// Reader of ../shared/models/go2/dart_reference.txt (DART 6.12 dynamics of go2.urdf at three states).
#include <Eigen/Core>
#include <array>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace legqp::test {

/// One CASE block of the reference file, in DART's coordinates ([omega_B; v_B] velocity order).
struct DartCase {
  std::string name;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 18, 1> q = Eigen::Matrix<double, 18, 1>::Zero(), dq = q, Cg = q, g = q, ddq = q, tau_id = q;
  Eigen::Matrix<double, 18, 18> M = Eigen::Matrix<double, 18, 18>::Zero();
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  double mass = 0.0;
  std::array<Eigen::Vector3d, 4> foot_pos, foot_vel;
};

namespace detail_dart {
inline std::vector<double> numbers_after(const std::string& line, const std::string& key) {
  std::vector<double> out;
  const auto pos = line.find(key);
  if (pos == std::string::npos) return out;
  std::istringstream is(line.substr(pos + key.size()));
  double v;
  while (is >> v) out.push_back(v);
  return out;
}
inline std::vector<double> all_numbers(const std::string& line) {
  std::vector<double> out;
  std::istringstream is(line);
  double v;
  while (is >> v) out.push_back(v);
  return out;
}
template <class V>
bool fill(V& v, const std::vector<double>& x) {
  if (static_cast<long>(x.size()) < v.size()) return false;
  for (long i = 0; i < v.size(); ++i) v[i] = x[i];
  return true;
}
}  // namespace detail_dart

/// Reads every CASE of the file; returns an empty vector when the file is missing or malformed.
inline std::vector<DartCase> read_dart_reference(const std::string& path) {
  using namespace detail_dart;
  std::ifstream in(path);
  std::vector<DartCase> cases;
  std::string line;
  bool ok = true;
  auto next_vec = [&](auto& v) {
    std::string l;
    ok = ok && std::getline(in, l) && fill(v, all_numbers(l));
  };
  while (std::getline(in, line)) {
    if (line.rfind("CASE ", 0) == 0) {
      cases.emplace_back();
      cases.back().name = line.substr(5, line.find(':') - 5);
      continue;
    }
    if (cases.empty()) continue;
    DartCase& c = cases.back();
    if (line.rfind("base position (world) =", 0) == 0) {
      ok = ok && fill(c.p, numbers_after(line, "="));
    } else if (line.rfind("base rotation matrix", 0) == 0) {
      Eigen::Matrix<double, 9, 1> r = Eigen::Matrix<double, 9, 1>::Zero();
      ok = ok && fill(r, numbers_after(line, "="));
      for (int i = 0; i < 9; ++i) c.R(i / 3, i % 3) = r[i];
    } else if (line.rfind("q  [DART", 0) == 0) {
      next_vec(c.q);
    } else if (line.rfind("dq [DART", 0) == 0) {
      next_vec(c.dq);
    } else if (line.rfind("M = mass matrix", 0) == 0) {
      for (int i = 0; i < 18; ++i) {
        Eigen::Matrix<double, 18, 1> row = Eigen::Matrix<double, 18, 1>::Zero();
        next_vec(row);
        c.M.row(i) = row.transpose();
      }
    } else if (line.rfind("Cg =", 0) == 0) {
      next_vec(c.Cg);
    } else if (line.rfind("g = gravity", 0) == 0) {
      next_vec(c.g);
    } else if (line.rfind("ddq ", 0) == 0) {
      next_vec(c.ddq);
    } else if (line.rfind("tau_ID", 0) == 0) {
      next_vec(c.tau_id);
    } else if (line.rfind("total mass =", 0) == 0) {
      const auto m = numbers_after(line, "total mass =");
      ok = ok && !m.empty() && fill(c.com, numbers_after(line, "CoM (world) ="));
      if (!m.empty()) c.mass = m[0];
    } else if (line.find("_foot frame origin (world) =") != std::string::npos) {
      static const std::array<std::string, 4> feet = {"FL", "FR", "RL", "RR"};
      for (int k = 0; k < 4; ++k)
        if (line.rfind(feet[k], 0) == 0) {
          ok = ok && fill(c.foot_pos[k], numbers_after(line, "origin (world) ="));
          ok = ok && fill(c.foot_vel[k], numbers_after(line, "linear velocity (world) ="));
        }
    }
  }
  if (!ok) cases.clear();
  return cases;
}

}  // namespace legqp::test
