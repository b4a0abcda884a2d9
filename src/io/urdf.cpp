// format_urdf() (urdf.hpp): numbers in the shortest decimal that reads back exactly.
#include "pantilt/io/urdf.hpp"

#include <sstream>

#include "pantilt/io/number_format.hpp"

namespace pantilt::io {

namespace {

std::string triple(const Eigen::Vector3d& v) {
  return shortest_decimal(v.x()) + " " + shortest_decimal(v.y()) + " " + shortest_decimal(v.z());
}

void revolute(std::ostringstream& out, const char* name, const char* parent, const char* child,
              const Eigen::Vector3d& origin, const Eigen::Vector3d& axis, const ServoMap& servo) {
  out << "  <joint name=\"" << name << "\" type=\"revolute\">\n"
      << "    <parent link=\"" << parent << "\"/>\n"
      << "    <child link=\"" << child << "\"/>\n"
      << "    <origin xyz=\"" << triple(origin) << "\" rpy=\"0 0 0\"/>\n"
      << "    <axis xyz=\"" << triple(axis) << "\"/>\n"
      << "    <limit lower=\"" << shortest_decimal(std::min(servo.min_rad(), servo.max_rad())) << "\" upper=\""
      << shortest_decimal(std::max(servo.min_rad(), servo.max_rad()))
      << "\" effort=\"1\" velocity=\"5\"/>\n"
      << "  </joint>\n";
}

}  // namespace

std::string format_urdf(const PanTiltModel& model, const std::string& robot_name) {
  const Eigen::Vector3d& p_pan = model.pan_axis.point();
  const Eigen::Vector3d& p_tilt = model.tilt_axis.point();
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n"
      << "<!-- A pantilt calibration as URDF. The base link is the camera at rest in OpenCV's optical axes\n"
      << "     (x right, y down, z forward); joint positions are the servo angles (rad) of the calibration\n"
      << "     file; limits are the servo pulse limits through the calibrated maps. -->\n"
      << "<robot name=\"" << robot_name << "\">\n"
      << "  <link name=\"pantilt_base\"/>\n"
      << "  <link name=\"pan_link\"/>\n"
      << "  <link name=\"tilt_link\"/>\n"
      << "  <link name=\"camera_optical_frame\"/>\n";
  revolute(out, "pan", "pantilt_base", "pan_link", p_pan, model.pan_axis.direction(), model.pan_servo);
  revolute(out, "tilt", "pan_link", "tilt_link", p_tilt - p_pan, model.tilt_axis.direction(), model.tilt_servo);
  out << "  <joint name=\"camera\" type=\"fixed\">\n"
      << "    <parent link=\"tilt_link\"/>\n"
      << "    <child link=\"camera_optical_frame\"/>\n"
      << "    <origin xyz=\"" << triple(-p_tilt) << "\" rpy=\"0 0 0\"/>\n"
      << "  </joint>\n"
      << "</robot>\n";
  return out.str();
}

}  // namespace pantilt::io
