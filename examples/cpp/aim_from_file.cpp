// Aims a calibrated rig: reads a calibration file and prints the pulses that put a target
// (metres, the camera at rest: x right, y down, z forward) on the image centre or a pixel.
//   aim_from_file calib.yaml X Y Z [U V]
#include <pantilt/core.hpp>
#include <pantilt/io/calibration_file.hpp>

#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) try {
  if (argc != 5 && argc != 7) {
    std::cerr << "usage: aim_from_file calib.yaml X Y Z [U V]\n";
    return 2;
  }
  const pantilt::PanTiltModel rig = pantilt::io::read_calibration(argv[1]).model;
  const Eigen::Vector3d target_m(std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4]));
  pantilt::AimOptions options;
  if (argc == 7) options.pixel = Eigen::Vector2d(std::atof(argv[5]), std::atof(argv[6]));
  const pantilt::AimResult aim = pantilt::aim(rig, target_m, options);
  if (aim.status != pantilt::AimStatus::ok) {
    std::cerr << pantilt::to_string(aim.status) << ": " << aim.message << "\n";
    return 3;
  }
  // A pulse beyond what the calibration saw: said, as pt_aim says it.
  if (!aim.warning.empty()) std::cerr << "warning: " << aim.warning << "\n";
  // Pulses that land arriving from below (docs/aiming.md), in the board's 0.5 us steps.
  std::cout << "pan " << pantilt::quantise_pulse_us(aim.pan_us) << " us, tilt "
            << pantilt::quantise_pulse_us(aim.tilt_us) << " us\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "aim_from_file: " << e.what() << "\n";
  return 2;
}
