// pt_calibrate's work, apart from its command line: read the dataset, calibrate, write.
#pragma once

#include <iosfwd>
#include <string>

namespace pantilt::apps {

struct CalibrateCommand {
  std::string dataset;
  std::string out;
  std::string method = "rigid";
  std::string report;  ///< optional: the summary also written here
  double pixel_sigma_px = 0.1;
  std::string noise = "auto";  ///< rgbd, isotropic, or auto (rgbd when frames.csv names depth images)
  double sigma_mm = 1.0;       ///< isotropic noise per coordinate
};

/// Returns the exit code: 0 written; 2 bad input or a failed fit (nothing is written).
int run_calibrate(const CalibrateCommand& command, std::ostream& out, std::ostream& err);

}  // namespace pantilt::apps
