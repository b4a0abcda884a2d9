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
  std::string report_dir;  ///< optional: report.png and report.txt written here
  std::string urdf;        ///< optional: the calibrated rig as URDF
  double pixel_sigma_px = 0.1;
  std::string noise = "auto";  ///< rgbd, isotropic, or auto (rgbd when frames.csv names depth images)
  double sigma_mm = 1.0;       ///< isotropic noise per coordinate
  bool corners_only = false;   ///< use corners.csv even when the dataset has images
  std::string mode = "auto";   ///< images: rgbd (depth), rgb (PnP) or auto (rgbd when every frame has depth)
  std::string save_corners;    ///< optional: the corners found in the images written here (corners.csv format)
  unsigned threads = 0;        ///< frames processed in parallel; 0: one per core
};

/// Returns the exit code: 0 written; 2 bad input or a failed fit (nothing is written).
int run_calibrate(const CalibrateCommand& command, std::ostream& out, std::ostream& err);

}  // namespace pantilt::apps
