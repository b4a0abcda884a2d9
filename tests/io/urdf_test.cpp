// The URDF export (urdf.hpp): it parses as XML (tinyxml2), and over random rigs and poses its
// chain base -> pan -> tilt -> camera reproduces world_T_camera; the limits are the servos'.
#include "pantilt/io/urdf.hpp"

#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <Eigen/Geometry>
#include <sstream>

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

/// A joint's transform at position q: T(origin) R(axis, q) (the origins have rpy 0).
Eigen::Isometry3d transform(const tinyxml2::XMLElement* j, double q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = triple(j->FirstChildElement("origin")->Attribute("xyz"));
  EXPECT_EQ(triple(j->FirstChildElement("origin")->Attribute("rpy")), Eigen::Vector3d::Zero());
  if (const tinyxml2::XMLElement* axis = j->FirstChildElement("axis")) {
    t.linear() = Eigen::AngleAxisd(q, triple(axis->Attribute("xyz")).normalized()).toRotationMatrix();
  }
  return t;
}

TEST(Urdf, ParsesAndItsChainReproducesWorldTCameraOverRandomRigs) {
  sim::Rng rng(31);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const PanTiltModel model = sim::random_scenario(seed).truth;
    tinyxml2::XMLDocument doc;
    ASSERT_EQ(doc.Parse(format_urdf(model, "rig").c_str()), tinyxml2::XML_SUCCESS) << doc.ErrorStr();
    ASSERT_STREQ(doc.RootElement()->Name(), "robot");
    const tinyxml2::XMLElement* pan = joint(doc, "pan");
    const tinyxml2::XMLElement* tilt = joint(doc, "tilt");
    const tinyxml2::XMLElement* camera = joint(doc, "camera");
    ASSERT_TRUE(pan && tilt && camera);
    EXPECT_STREQ(pan->FirstChildElement("parent")->Attribute("link"), "pantilt_base");
    EXPECT_STREQ(camera->FirstChildElement("child")->Attribute("link"), "camera_optical_frame");
    EXPECT_NEAR(pan->FirstChildElement("limit")->DoubleAttribute("lower"), model.pan_servo.min_rad(), 1e-12);
    EXPECT_NEAR(tilt->FirstChildElement("limit")->DoubleAttribute("upper"), model.tilt_servo.max_rad(), 1e-12);
    for (int pose = 0; pose < 10; ++pose) {
      const double q_pan = sim::uniform(rng, model.pan_servo.min_rad(), model.pan_servo.max_rad());
      const double q_tilt = sim::uniform(rng, model.tilt_servo.min_rad(), model.tilt_servo.max_rad());
      const Eigen::Isometry3d chain = transform(pan, q_pan) * transform(tilt, q_tilt) * transform(camera, 0.0);
      const Eigen::Isometry3d expected = model.world_T_camera(q_pan, q_tilt);
      EXPECT_LT((chain.matrix() - expected.matrix()).norm(), 1e-12) << "seed " << seed << " pose " << pose;
    }
  }
}

}  // namespace
}  // namespace pantilt::io
