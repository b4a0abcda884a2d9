// pt_calibrate: both axes and both servo maps from a dataset (pipeline::calibrate_dataset:
// the 3D corners found in its images, or its corners.csv), then the calibration file and
// whatever else was asked for, all prepared before any is written.
#include "pt_calibrate/calibrate_command.hpp"

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <ostream>

#include "common/parse.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/device/servo_link.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/camera_file.hpp"
#include "pantilt/io/urdf.hpp"
#include "pantilt/pipeline/calibrate_dataset.hpp"
#include "pantilt/report/calibration_report.hpp"
#include "pantilt/report/calibration_summary.hpp"
#include "pantilt/version.hpp"

namespace pantilt::apps {
namespace {

pipeline::DatasetOptions dataset_options(const CalibrateCommand& command, std::ostream& err) {
  pipeline::DatasetOptions options = pipeline::dataset_options(command.choices);
  if (::isatty(STDERR_FILENO) != 0) {
    options.progress = [&err](int done, int total) {
      err << "\rpt_calibrate: finding the board in frame " << done << "/" << total << (done == total ? "\n" : "")
          << std::flush;
    };
  }
  options.warning = [&err](const std::string& warning) { err << "pt_calibrate: warning: " << warning << "\n"; };
  return options;
}

}  // namespace

int run_calibrate(const CalibrateCommand& given, std::ostream& out, std::ostream& err) {
  try {
    CalibrateCommand command = given;
    if (!command.urdf.empty()) io::check_urdf_options(command.urdf_options);
    if (!command.device.empty()) {
      if (!command.dataset.empty()) throw InputError("--dataset and --device exclude each other: a live session writes --save-dataset");
      if (command.camera.empty() || command.save_dataset.empty()) {
        throw InputError("a live session (--device) needs --camera and --save-dataset");
      }
      run_live_session(command, out, err);
      command.dataset = command.save_dataset;
    } else if (command.dataset.empty()) {
      throw InputError("--dataset is needed (or --device, --camera and --save-dataset for a live session)");
    }
    const pipeline::DatasetOptions options = dataset_options(command, err);
    const pipeline::DatasetCalibration calibrated = pipeline::calibrate_dataset(command.dataset, options);
    const pipeline::DatasetInput& input = calibrated.input;
    for (const std::string& warning : calibrated.result.warnings) err << "pt_calibrate: warning: " << warning << "\n";
    if (!input.from_images && !command.save_corners.empty()) throw InputError("--save-corners needs the images (not --corners-only)");

    const std::string text = input.source + "\n" + report::format_summary(calibrated.result, input.input);
    const std::string urdf = command.urdf.empty() ? "" : io::format_urdf(calibrated.result.model, command.urdf_options);
    io::write_calibration(command.out,
                          pipeline::calibration_record(calibrated, std::string("pt_calibrate (pantilt) ") + kVersion, io::utc_timestamp()));
    if (!command.report.empty()) io::write_file_atomically(command.report, text);
    if (!command.save_corners.empty()) io::write_file_atomically(command.save_corners, io::format_corners(input.corners));
    if (!command.urdf.empty()) io::write_file_atomically(command.urdf, urdf);
    if (!command.export_camera.empty()) io::write_opencv_camera(command.export_camera, calibrated.result.model.camera);
    if (!command.report_dir.empty()) {
      // The rest frame's image when there is one, else the report draws on a grey canvas.
      const io::Dataset& dataset = calibrated.dataset;
      const io::DatasetFrame& rest = dataset.frames[std::size_t(std::max(0, dataset.rest_frame))];
      const cv::Mat rest_image = rest.color.empty() ? cv::Mat() : cv::imread((dataset.directory / rest.color).string());
      report::write_calibration_report(
          command.report_dir, report::draw_calibration_report(input.input, calibrated.result, rest_image, text), text);
    }
    out << text << "wrote " << command.out << "\n";
    if (!command.report_dir.empty()) out << "wrote " << command.report_dir << "/report.png and report.txt\n";
    return kExitOk;
  } catch (const device::DeviceError& e) {
    err << "pt_calibrate: " << e.what() << "\n";
    return kExitDevice;
  } catch (const std::exception& e) {
    err << "pt_calibrate: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace pantilt::apps
