// Aims a rig described in code, through the installed core headers and library only (Eigen,
// no file formats): the aim must put the target on the optical axis. Exits non-zero if not.
#include <pantilt/core.hpp>

#include <cmath>
#include <cstdio>

int main() {
  using Eigen::Vector3d;
  pantilt::PinholeCamera camera;
  camera.width = 1280;
  camera.height = 720;
  camera.fx = camera.fy = 900.0;
  camera.cx = 639.5;
  camera.cy = 359.5;
  const pantilt::ServoMap servo(1500.0, pantilt::deg_to_rad(0.09), 600.0, 2400.0);
  const pantilt::PanTiltModel rig{pantilt::RotationAxis(Vector3d(0.02, -1.0, 0.01), Vector3d(0.01, 0.0, -0.04)),
                                  pantilt::RotationAxis(Vector3d(1.0, 0.01, -0.02), Vector3d(0.0, 0.03, -0.02)),
                                  servo, servo, camera};
  const Vector3d target_m(0.4, -0.3, 2.0);
  const pantilt::AimResult aim = pantilt::aim(rig, target_m);
  const Vector3d seen = rig.camera_from_world(target_m, aim.pan_rad, aim.tilt_rad);
  std::printf("core consumer: %s pan %.3f us tilt %.3f us, off axis %.3g m\n", pantilt::to_string(aim.status), aim.pan_us,
              aim.tilt_us, std::hypot(seen.x(), seen.y()));
  return aim.status == pantilt::AimStatus::ok && std::hypot(seen.x(), seen.y()) < 1e-9 ? 0 : 1;
}
