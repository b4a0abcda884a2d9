// format_urdf() (urdf.hpp): numbers in the shortest decimal that reads back exactly.
#include "pantilt/io/urdf.hpp"

#include <cctype>
#include <cmath>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/io/number_format.hpp"

namespace pantilt::io {

namespace {

/// Optical (x right, y down, z forward) to body axes (x forward, y left, z up).
Eigen::Matrix3d body_from_optical() {
  Eigen::Matrix3d r;
  r << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return r;
}

std::string triple(const Eigen::Vector3d& v) {
  return shortest_decimal(v.x()) + " " + shortest_decimal(v.y()) + " " + shortest_decimal(v.z());
}

/// A letter, then letters, digits and '_' (ROS names); empty too when `allow_empty`.
void check_name(const std::string& name, const char* what, bool allow_empty) {
  bool ok = allow_empty || !name.empty();
  for (std::size_t i = 0; ok && i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    ok = i == 0 ? std::isalpha(c) != 0 : (std::isalnum(c) != 0 || c == '_');
  }
  if (!ok) {
    throw InputError(std::string("URDF ") + what + " '" + name +
                                "' is not a ROS name (a letter, then letters, digits and '_')");
  }
}

struct Writer {
  std::ostringstream out;
  const UrdfOptions& options;

  void link(const char* name) { out << "  <link name=\"" << options.prefix << name << "\"/>\n"; }

  void joint(const char* name, const char* type, const char* parent, const char* child, const Eigen::Vector3d& origin,
             const char* rpy) {
    out << "  <joint name=\"" << options.prefix << name << "\" type=\"" << type << "\">\n"
        << "    <parent link=\"" << options.prefix << parent << "\"/>\n"
        << "    <child link=\"" << options.prefix << child << "\"/>\n"
        << "    <origin xyz=\"" << triple(origin) << "\" rpy=\"" << rpy << "\"/>\n";
  }

  void revolute(const char* name, const char* parent, const char* child, const Eigen::Vector3d& origin,
                const Eigen::Vector3d& axis, const ServoMap& servo) {
    joint(name, "revolute", parent, child, origin, "0 0 0");
    out << "    <axis xyz=\"" << triple(axis) << "\"/>\n"
        << "    <limit lower=\"" << shortest_decimal(std::min(servo.min_rad(), servo.max_rad())) << "\" upper=\""
        << shortest_decimal(std::max(servo.min_rad(), servo.max_rad())) << "\" effort=\""
        << shortest_decimal(options.effort_n_m) << "\" velocity=\"" << shortest_decimal(options.velocity_rad_s)
        << "\"/>\n"
        << "  </joint>\n";
  }
};

}  // namespace

void check_urdf_options(const UrdfOptions& options) {
  check_name(options.prefix, "prefix", true);
  check_name(options.robot_name, "robot name", false);
  if (!std::isfinite(options.effort_n_m) || options.effort_n_m <= 0.0) {
    throw InputError("URDF effort must be a positive number of N m, not " + shortest_decimal(options.effort_n_m));
  }
  if (!std::isfinite(options.velocity_rad_s) || options.velocity_rad_s <= 0.0) {
    throw InputError("URDF velocity must be a positive number of rad/s, not " +
                                shortest_decimal(options.velocity_rad_s));
  }
}

std::string format_urdf(const PanTiltModel& model, const UrdfOptions& options) {
  check_urdf_options(options);
  const Eigen::Matrix3d r = body_from_optical();
  const Eigen::Vector3d p_pan = r * model.pan_axis.point();
  const Eigen::Vector3d p_tilt = r * model.tilt_axis.point();
  Writer w{{}, options};
  w.out << "<?xml version=\"1.0\"?>\n"
        << "<!-- A pantilt calibration as URDF (REP 103/105). " << options.prefix
        << "base_link is the camera at rest in body axes (x forward, y left, z up);\n"
        << "     " << options.prefix
        << "camera_optical_frame is the camera in OpenCV's optical axes (x right, y down, z forward). Joint\n"
        << "     positions are the servo angles (rad) of the calibration file; limits are the servo pulse limits\n"
        << "     through the calibrated maps. -->\n"
        << "<robot name=\"" << options.robot_name << "\">\n";
  for (const char* link : {"base_link", "pan_link", "tilt_link", "camera_link", "camera_optical_frame"}) w.link(link);
  w.revolute("pan", "base_link", "pan_link", p_pan, r * model.pan_axis.direction(), model.pan_servo);
  w.revolute("tilt", "pan_link", "tilt_link", p_tilt - p_pan, r * model.tilt_axis.direction(), model.tilt_servo);
  w.joint("camera", "fixed", "tilt_link", "camera_link", -p_tilt, "0 0 0");
  w.out << "  </joint>\n";
  w.joint("camera_optical", "fixed", "camera_link", "camera_optical_frame", Eigen::Vector3d::Zero(),
          "-1.5707963267948966 0 -1.5707963267948966");
  w.out << "  </joint>\n"
        << "</robot>\n";
  return w.out.str();
}

}  // namespace pantilt::io
