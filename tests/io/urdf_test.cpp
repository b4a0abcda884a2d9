// The URDF export (urdf.hpp): it parses as XML (tinyxml2), and over random rigs and poses its
// chain base_link -> pan -> tilt -> camera_link -> camera_optical_frame reproduces
// world_T_camera in body axes (REP 103); the limits are the servos'; the prefix names all.
#include "pantilt/io/urdf.hpp"

#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/sim/random.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::io {
namespace {

Eigen::Vector3d triple(const char* text) {
  std::istringstream in(text);
  Eigen::Vector3d v;
  in >> v.x() >> v.y() >> v.z();
  return v;
}

const tinyxml2::XMLElement* joint(const tinyxml2::XMLDocument& doc, const std::string& name) {
  for (const tinyxml2::XMLElement* j = doc.RootElement()->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    if (name == j->Attribute("name")) return j;
  }
  return nullptr;
}

/// A joint's transform at position q, as URDF defines it: T(xyz) Rz(yaw) Ry(pitch) Rx(roll)
/// R(axis, q).
Eigen::Isometry3d transform(const tinyxml2::XMLElement* j, double q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = triple(j->FirstChildElement("origin")->Attribute("xyz"));
  const Eigen::Vector3d rpy = triple(j->FirstChildElement("origin")->Attribute("rpy"));
  t.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  if (const tinyxml2::XMLElement* axis = j->FirstChildElement("axis")) {
    t.linear() = t.linear() * Eigen::AngleAxisd(q, triple(axis->Attribute("xyz")).normalized()).toRotationMatrix();
  }
  return t;
}

const char* parent(const tinyxml2::XMLElement* j) { return j->FirstChildElement("parent")->Attribute("link"); }
const char* child(const tinyxml2::XMLElement* j) { return j->FirstChildElement("child")->Attribute("link"); }

TEST(Urdf, ParsesAndItsChainReproducesWorldTCameraInBodyAxesOverRandomRigs) {
  // Optical to body axes (REP 103): x forward = z optical, y left = -x, z up = -y.
  Eigen::Isometry3d body_from_optical = Eigen::Isometry3d::Identity();
  body_from_optical.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  sim::Rng rng(31);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const PanTiltModel model = sim::random_scenario(seed).truth;
    UrdfOptions options;
    options.robot_name = "rig";
    options.prefix = seed % 2 == 0 ? "" : "left_";
    const std::string& p = options.prefix;
    tinyxml2::XMLDocument doc;
    ASSERT_EQ(doc.Parse(format_urdf(model, options).c_str()), tinyxml2::XML_SUCCESS) << doc.ErrorStr();
    ASSERT_STREQ(doc.RootElement()->Name(), "robot");
    EXPECT_STREQ(doc.RootElement()->Attribute("name"), "rig");
    const tinyxml2::XMLElement* pan = joint(doc, p + "pan");
    const tinyxml2::XMLElement* tilt = joint(doc, p + "tilt");
    const tinyxml2::XMLElement* camera = joint(doc, p + "camera");
    const tinyxml2::XMLElement* optical = joint(doc, p + "camera_optical");
    ASSERT_TRUE(pan && tilt && camera && optical);
    // One chain, each joint's child the next one's parent.
    EXPECT_EQ(parent(pan), p + "base_link");
    EXPECT_STREQ(child(pan), parent(tilt));
    EXPECT_STREQ(child(tilt), parent(camera));
    EXPECT_EQ(child(camera), p + "camera_link");
    EXPECT_STREQ(child(camera), parent(optical));
    EXPECT_EQ(child(optical), p + "camera_optical_frame");
    EXPECT_STREQ(optical->FirstChildElement("origin")->Attribute("rpy"), "-1.5707963267948966 0 -1.5707963267948966");
    EXPECT_NEAR(pan->FirstChildElement("limit")->DoubleAttribute("lower"), model.pan_servo.min_rad(), 1e-12);
    EXPECT_NEAR(tilt->FirstChildElement("limit")->DoubleAttribute("upper"), model.tilt_servo.max_rad(), 1e-12);
    EXPECT_EQ(pan->FirstChildElement("limit")->DoubleAttribute("effort"), 1.0);
    EXPECT_EQ(tilt->FirstChildElement("limit")->DoubleAttribute("velocity"), 5.0);
    for (int pose = 0; pose < 10; ++pose) {
      const double q_pan = sim::uniform(rng, model.pan_servo.min_rad(), model.pan_servo.max_rad());
      const double q_tilt = sim::uniform(rng, model.tilt_servo.min_rad(), model.tilt_servo.max_rad());
      const Eigen::Isometry3d chain =
          transform(pan, q_pan) * transform(tilt, q_tilt) * transform(camera, 0.0) * transform(optical, 0.0);
      const Eigen::Isometry3d expected = body_from_optical * model.world_T_camera(q_pan, q_tilt);
      EXPECT_LT((chain.matrix() - expected.matrix()).norm(), 1e-12) << "seed " << seed << " pose " << pose;
    }
  }
}

TEST(Urdf, RefusesNamesAndLimitsItCannotWrite) {
  const PanTiltModel model = sim::random_scenario(1).truth;
  UrdfOptions options;
  options.effort_n_m = 0.2;
  options.velocity_rad_s = 10.0;
  EXPECT_NE(format_urdf(model, options).find("effort=\"0.2\" velocity=\"10\""), std::string::npos);
  const auto refused = [&](UrdfOptions bad, const std::string& message) {
    try {
      format_urdf(model, bad);
      ADD_FAILURE() << "accepted; expected: " << message;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  UrdfOptions bad = options;
  bad.prefix = "left rig\"";
  refused(bad, "URDF prefix 'left rig\"' is not a ROS name");
  bad = options;
  bad.prefix = "2_";
  refused(bad, "prefix '2_'");
  bad = options;
  bad.robot_name = "";
  refused(bad, "robot name ''");
  bad = options;
  bad.effort_n_m = 0.0;
  refused(bad, "effort must be a positive number of N m, not 0");
  bad = options;
  bad.velocity_rad_s = std::nan("");
  refused(bad, "velocity must be a positive number of rad/s");
}

}  // namespace
}  // namespace pantilt::io
