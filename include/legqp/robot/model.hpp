#pragma once
/// \file model.hpp
/// \brief How a robot is described to `FloatingBaseDynamics`: URDF-shaped tables of links and joints, and the
/// compile-time tree (bodies, parents, feet) derived from them.
///
/// A description type `D` provides
/// - `static constexpr std::array<UrdfInertial, L> kLinks` (links with mass; massless frames may be left out),
/// - `static constexpr std::array<UrdfJoint, J> kJoints` (parents listed before their children),
/// - `static constexpr std::string_view kRootLink` (the floating base link),
/// - `static constexpr std::array<std::string_view, F> kFeet` (contact links; the contact point is the link origin).
/// Each revolute joint makes one body; every fixed joint merges its child into the body of its parent.
/// Bodies are numbered 0 (the base) and then 1 + the revolute joints in table order, so the joint coordinates
/// follow the table order.

#include <array>
#include <cstddef>
#include <string_view>

namespace legqp {

/// \brief The `<inertial>` of one URDF link (origin rpy must be zero; the tests check it).
struct UrdfInertial {
  std::string_view link;
  double mass = 0.0;
  std::array<double, 3> com{};      ///< inertial origin xyz in the link frame
  std::array<double, 6> inertia{};  ///< ixx, ixy, ixz, iyy, iyz, izz about the CoM, link axes
};

/// Joint kinds a description may use.
enum class UrdfJointType { kFixed, kRevolute };

/// \brief One URDF `<joint>`: origin of the child link frame in the parent link frame, axis in the child frame,
/// and the `<limit>` values (zero for fixed joints).
struct UrdfJoint {
  std::string_view name, parent, child;
  UrdfJointType type = UrdfJointType::kFixed;
  std::array<double, 3> xyz{}, rpy{}, axis{};
  double lower = 0.0, upper = 0.0, effort = 0.0, velocity = 0.0;
};

namespace detail {

template <class D>
constexpr int joint_with_child(std::string_view link) noexcept {
  for (std::size_t j = 0; j < D::kJoints.size(); ++j)
    if (D::kJoints[j].child == link) return static_cast<int>(j);
  return -1;
}

template <class D>
constexpr int count_revolute() noexcept {
  int n = 0;
  for (const auto& j : D::kJoints) n += (j.type == UrdfJointType::kRevolute) ? 1 : 0;
  return n;
}

// Body index of the revolute joint at table position j: 1 + number of revolute joints before it.
template <class D>
constexpr int body_of_joint(int j) noexcept {
  int n = 1;
  for (int k = 0; k < j; ++k) n += (D::kJoints[k].type == UrdfJointType::kRevolute) ? 1 : 0;
  return n;
}

// Body a link belongs to after merging fixed joints: walk up until a revolute joint or the root. -1 if unknown.
template <class D>
constexpr int body_of_link(std::string_view link) noexcept {
  for (std::size_t guard = 0; guard <= D::kJoints.size(); ++guard) {
    if (link == D::kRootLink) return 0;
    const int j = joint_with_child<D>(link);
    if (j < 0) return -1;
    if (D::kJoints[j].type == UrdfJointType::kRevolute) return body_of_joint<D>(j);
    link = D::kJoints[j].parent;
  }
  return -1;
}

}  // namespace detail

/// \brief The compile-time tree of a description: sizes, body parents, joint table rows, feet bodies.
template <class D>
struct TreeTopology {
  static constexpr int kNj = detail::count_revolute<D>();  ///< actuated (revolute) joints
  static constexpr int kNb = kNj + 1;                       ///< moving bodies, base included
  static constexpr int kNv = kNj + 6;                       ///< velocity dimension (floating base + joints)
  static constexpr int kNf = static_cast<int>(D::kFeet.size());

  /// Table row (in D::kJoints) of each body's revolute joint; -1 for the base.
  static constexpr std::array<int, kNb> kJointRow = [] {
    std::array<int, kNb> rows{};
    rows[0] = -1;
    int b = 1;
    for (std::size_t j = 0; j < D::kJoints.size(); ++j)
      if (D::kJoints[j].type == UrdfJointType::kRevolute) rows[b++] = static_cast<int>(j);
    return rows;
  }();
  /// Parent body of each body (-1 for the base).
  static constexpr std::array<int, kNb> kParent = [] {
    std::array<int, kNb> p{};
    p[0] = -1;
    for (int b = 1; b < kNb; ++b) p[b] = detail::body_of_link<D>(D::kJoints[kJointRow[b]].parent);
    return p;
  }();
  /// Body carrying each foot.
  static constexpr std::array<int, kNf> kFootBody = [] {
    std::array<int, kNf> fb{};
    for (int f = 0; f < kNf; ++f) fb[f] = detail::body_of_link<D>(D::kFeet[f]);
    return fb;
  }();

  /// True when every joint's parent body precedes it and every foot is found (static_asserted by the users).
  static constexpr bool valid() noexcept {
    for (int b = 1; b < kNb; ++b)
      if (kParent[b] < 0 || kParent[b] >= b) return false;  // parents first: the recursions rely on it
    for (int f = 0; f < kNf; ++f)
      if (kFootBody[f] < 0) return false;
    return true;
  }
};

}  // namespace legqp
