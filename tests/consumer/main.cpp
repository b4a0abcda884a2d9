// Writes a calibration, reads it back and aims with it, through the installed headers and
// library only. Exits non-zero if anything is off.
#include <pantilt/pantilt.hpp>
#include <pantilt/sim/presets.hpp>
#include <pantilt/version.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  pantilt::io::write_calibration(argv[1], {pantilt::sim::paper_model()});
  const pantilt::PanTiltModel model = pantilt::io::read_calibration(argv[1]).model;
  const Eigen::Vector3d target = model.world_from_camera(Eigen::Vector3d(0, 0, 2), 0.2, 0.1);
  const pantilt::AimResult aim = pantilt::aim(model, target);
  std::printf("pantilt %s: %s pan %.6f tilt %.6f residual %.3g m\n", pantilt::kVersion,
              pantilt::to_string(aim.status), aim.pan_rad, aim.tilt_rad, aim.residual_m);
  const bool ok = aim.status == pantilt::AimStatus::ok && std::abs(aim.pan_rad - 0.2) < 1e-9 &&
                  std::abs(aim.tilt_rad - 0.1) < 1e-9;
  return ok ? 0 : 1;
}
