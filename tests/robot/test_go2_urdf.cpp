// Every Go2 constant in include/legqp/robot/go2.hpp, checked against ../shared/models/go2/go2.urdf.
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "legqp/robot/robot.hpp"
#include "test_paths.hpp"

namespace {

using legqp::Go2;
using legqp::UrdfJointType;

std::array<double, 3> triple(const char* text) {
  std::array<double, 3> v{0.0, 0.0, 0.0};
  if (!text) return v;
  std::istringstream is(text);
  is >> v[0] >> v[1] >> v[2];
  return v;
}
double attr(const tinyxml2::XMLElement* e, const char* name) {
  const char* t = e ? e->Attribute(name) : nullptr;
  return t ? std::stod(t) : 0.0;
}

class Go2Urdf : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(doc_.LoadFile(legqp::test::shared_path("models/go2/go2.urdf").c_str()), tinyxml2::XML_SUCCESS);
    robot_ = doc_.FirstChildElement("robot");
    ASSERT_NE(robot_, nullptr);
    for (auto* l = robot_->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) links_[l->Attribute("name")] = l;
    for (auto* j = robot_->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) joints_[j->Attribute("name")] = j;
  }
  double mass_of(const std::string& link) const {
    const auto* in = links_.at(link)->FirstChildElement("inertial");
    return in ? attr(in->FirstChildElement("mass"), "value") : 0.0;
  }
  tinyxml2::XMLDocument doc_;
  tinyxml2::XMLElement* robot_ = nullptr;
  std::map<std::string, tinyxml2::XMLElement*> links_, joints_;
};

TEST_F(Go2Urdf, EveryLinkInertialMatches) {
  for (const legqp::UrdfInertial& l : Go2::kLinks) {
    const std::string name(l.link);
    ASSERT_TRUE(links_.count(name)) << name;
    const auto* in = links_[name]->FirstChildElement("inertial");
    ASSERT_NE(in, nullptr) << name;
    EXPECT_DOUBLE_EQ(l.mass, attr(in->FirstChildElement("mass"), "value")) << name;
    const auto* origin = in->FirstChildElement("origin");
    const auto xyz = triple(origin ? origin->Attribute("xyz") : nullptr);
    const auto rpy = triple(origin ? origin->Attribute("rpy") : nullptr);
    for (int i = 0; i < 3; ++i) {
      EXPECT_DOUBLE_EQ(l.com[i], xyz[i]) << name;
      EXPECT_EQ(rpy[i], 0.0) << name << ": the model assumes inertial frames aligned with the link";
    }
    const auto* I = in->FirstChildElement("inertia");
    const char* keys[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
    for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(l.inertia[i], attr(I, keys[i])) << name << " " << keys[i];
  }
}

TEST_F(Go2Urdf, LinksLeftOutAreMassless) {
  double total = 0.0;
  for (const auto& [name, el] : links_) {
    const double m = mass_of(name);
    total += m;
    bool listed = false;
    for (const auto& l : Go2::kLinks) listed = listed || l.link == name;
    if (!listed) {
      EXPECT_EQ(m, 0.0) << name << " has mass but is not in the model";
    }
  }
  EXPECT_NEAR(total, 16.087, 1e-12);
  EXPECT_NEAR(legqp::Go2Dynamics().total_mass(), total, 1e-12);
}

TEST_F(Go2Urdf, EveryJointMatches) {
  for (const legqp::UrdfJoint& j : Go2::kJoints) {
    const std::string name(j.name);
    ASSERT_TRUE(joints_.count(name)) << name;
    const auto* e = joints_[name];
    EXPECT_EQ(std::string(e->FirstChildElement("parent")->Attribute("link")), j.parent) << name;
    EXPECT_EQ(std::string(e->FirstChildElement("child")->Attribute("link")), j.child) << name;
    const std::string type = e->Attribute("type");
    EXPECT_EQ(type, j.type == UrdfJointType::kRevolute ? "revolute" : "fixed") << name;
    const auto* origin = e->FirstChildElement("origin");
    const auto xyz = triple(origin->Attribute("xyz"));
    const auto rpy = triple(origin->Attribute("rpy"));
    const auto* axis_el = e->FirstChildElement("axis");
    const auto axis = triple(axis_el ? axis_el->Attribute("xyz") : nullptr);
    for (int i = 0; i < 3; ++i) {
      EXPECT_DOUBLE_EQ(j.xyz[i], xyz[i]) << name;
      EXPECT_DOUBLE_EQ(j.rpy[i], rpy[i]) << name;
      if (j.type == UrdfJointType::kRevolute) {
        EXPECT_DOUBLE_EQ(j.axis[i], axis[i]) << name;
      }
    }
    if (j.type == UrdfJointType::kRevolute) {
      const auto* lim = e->FirstChildElement("limit");
      ASSERT_NE(lim, nullptr) << name;
      EXPECT_DOUBLE_EQ(j.lower, attr(lim, "lower")) << name;
      EXPECT_DOUBLE_EQ(j.upper, attr(lim, "upper")) << name;
      EXPECT_DOUBLE_EQ(j.effort, attr(lim, "effort")) << name;
      EXPECT_DOUBLE_EQ(j.velocity, attr(lim, "velocity")) << name;
    }
  }
  // Every URDF joint that is not in the table leads to a massless leaf (a frame).
  for (const auto& [name, e] : joints_) {
    bool listed = false;
    for (const auto& j : Go2::kJoints) listed = listed || j.name == name;
    if (listed) continue;
    const std::string child = e->FirstChildElement("child")->Attribute("link");
    EXPECT_EQ(mass_of(child), 0.0) << name;
    EXPECT_EQ(std::string(e->Attribute("type")), "fixed") << name;
    for (const auto& [n2, e2] : joints_) EXPECT_NE(std::string(e2->FirstChildElement("parent")->Attribute("link")), child);
  }
}

TEST(Go2Tree, TopologyAndMergedBodies) {
  using T = legqp::TreeTopology<Go2>;
  static_assert(T::kNj == 12 && T::kNb == 13 && T::kNv == 18 && T::kNf == 4);
  constexpr std::array<int, 13> parent = {-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 0, 10, 11};
  static_assert(T::kParent == parent);
  static_assert(T::kFootBody == std::array<int, 4>{3, 6, 9, 12});
  auto dyn = std::make_unique<legqp::Go2Dynamics>();
  const char* legs[4] = {"FL", "FR", "RL", "RR"};
  const char* parts[3] = {"hip", "thigh", "calf"};
  for (int leg = 0; leg < 4; ++leg)
    for (int k = 0; k < 3; ++k) {
      const auto& j = legqp::Go2Dynamics::joint(3 * leg + k);
      EXPECT_EQ(j.name, std::string(legs[leg]) + "_" + parts[k] + "_joint");  // the DART / MuJoCo order
    }
  for (int k = 0; k < 4; ++k) EXPECT_LT((dyn->foot_offset(k) - Eigen::Vector3d(0, 0, -0.213)).norm(), 1e-15);
  // Base: trunk + two head links + four hip rotors; hip: hip + thigh rotor; thigh: thigh + calf rotor; calf: + foot.
  EXPECT_NEAR(dyn->body_inertia(0).mass, 6.921 + 0.002 + 4 * 0.089, 1e-12);
  for (int leg = 0; leg < 4; ++leg) {
    EXPECT_NEAR(dyn->body_inertia(1 + 3 * leg).mass, 0.678 + 0.089, 1e-12);
    EXPECT_NEAR(dyn->body_inertia(2 + 3 * leg).mass, 1.152 + 0.089, 1e-12);
    EXPECT_NEAR(dyn->body_inertia(3 + 3 * leg).mass, 0.154 + 0.04, 1e-12);
  }
  // The calf's CoM moves towards the foot by the foot's share.
  const double z = (0.154 * -0.115 + 0.04 * -0.213) / 0.194;
  EXPECT_NEAR(dyn->body_inertia(3).com.z(), z, 1e-15);
  EXPECT_DOUBLE_EQ(legqp::Go2Dynamics::effort_limits()[2], 45.43);
}

}  // namespace
