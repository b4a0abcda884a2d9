// libFuzzer target of the file readers (pantilt::io): the calibration file, rig.yaml,
// frames.csv, corners.csv and the OpenCV/ROS camera files, parsed from arbitrary bytes. Every
// input must end in a value or in pantilt::Error (InputError naming the file and line); any
// other exception, a crash or a sanitizer report is a bug. A calibration that parses must
// read back from its own formatted text to the same text (the writer's exact round trip).
// The first byte picks the reader.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "pantilt/core/error.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/camera_file.hpp"
#include "pantilt/io/dataset.hpp"

using namespace pantilt;

namespace {

io::DatasetRig small_rig() {
  io::DatasetRig rig;
  rig.board.cols = 4;
  rig.board.rows = 3;
  rig.board.square_m = 0.05;
  return rig;
}

void fuzz(std::uint8_t reader, const std::string& text) {
  switch (reader % 5) {
    case 0: {
      const io::Calibration read = io::parse_calibration(text, "calib.yaml");
      const std::string formatted = io::format_calibration(read);
      if (io::format_calibration(io::parse_calibration(formatted, "again.yaml")) != formatted) std::abort();
      break;
    }
    case 1:
      io::format_rig(io::parse_rig(text, "rig.yaml"));
      break;
    case 2:
      io::format_frames(io::parse_frames(text, "frames.csv"));
      break;
    case 3: {
      const std::vector<io::DatasetFrame> frames = io::parse_frames("frame,pan_us,tilt_us,color,depth\n0,1500,1500,,\n1,1600,1500,,\n", "f.csv");
      io::format_corners(io::parse_corners(text, "corners.csv", small_rig(), frames));
      break;
    }
    default:
      io::parse_camera_file(text, "camera.yaml");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  try {
    fuzz(data[0], std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  } catch (const Error&) {
    // refused, with a message: as it should be
  }
  return 0;
}
