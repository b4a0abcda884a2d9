// pt_calibrate: both axes and both servo maps from a dataset (pipeline::calibrate_dataset:
// the 3D corners found in its images, or its corners.csv), then the calibration file and
// whatever else was asked for, all prepared before any is written.
#include "pt_calibrate/calibrate_command.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>

#include "common/parse.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/device/servo_link.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/camera_file.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/io/urdf.hpp"
#include "pantilt/pipeline/calibrate_dataset.hpp"
#include "pantilt/report/dataset_report.hpp"
#include "pantilt/version.hpp"

namespace pantilt::apps {

std::atomic<bool> interrupted{false};
namespace {

pipeline::DatasetOptions dataset_options(const CalibrateCommand& command, std::ostream& err) {
  pipeline::DatasetOptions options = pipeline::dataset_options(command.choices);
  if (::isatty(STDERR_FILENO) != 0) {
    options.progress = [&err](int done, int total) {
      err << "\rpt_calibrate: finding the board: " << done << "/" << total << " frames" << (done == total ? "\n" : "")
          << std::flush;
    };
  }
  options.warning = [&err](const std::string& warning) { err << "pt_calibrate: warning: " << warning << "\n"; };
  // Ctrl-C stops the board search within a frame and the fit within an iteration.
  const auto progress = options.progress;
  options.progress = [progress](int done, int total) {
    if (interrupted) throw Cancelled("stopped while finding the board");
    if (progress) progress(done, total);
  };
  options.fit.cancelled = [] { return interrupted.load(); };
  return options;
}

/// Refuses, before any work, outputs that are one file or would replace what the run reads:
/// the dataset's files and images (a live session's, those it will write), --rig and
/// --camera-file.
void check_paths(const CalibrateCommand& command) {
  namespace fs = std::filesystem;
  const bool live = !command.device.empty();
  const fs::path dataset = live ? command.save_dataset : command.dataset;
  const std::string whose = live ? "the session's dataset's " : "the dataset's ";
  std::vector<io::NamedPath> inputs{{command.choices.camera_file, "--camera-file"}, {command.rig, "--rig"}};
  if (!dataset.empty()) {
    for (const char* name : {"rig.yaml", "frames.csv", "corners.csv", "truth.yaml"}) {
      inputs.push_back({dataset / name, whose + name});
    }
    if (live) {
      for (const char* tree : {"color", "depth"}) inputs.push_back({dataset / tree, whose + tree + " images", true});
    } else {
      // The images frames.csv names; a frames.csv that cannot be read is told by the dataset's reader.
      try {
        const fs::path frames_csv = dataset / "frames.csv";
        std::error_code error;
        if (!fs::is_regular_file(frames_csv, error) || fs::file_size(frames_csv, error) > (std::uintmax_t(1) << 26)) {
          throw FileError("not read here");
        }
        std::ifstream file(frames_csv);
        const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
        for (const io::DatasetFrame& frame : io::parse_frames(text, frames_csv.string())) {
          for (const std::string* image : {&frame.color, &frame.depth}) {
            if (!image->empty()) inputs.push_back({dataset / *image, whose + "image " + *image});
          }
        }
      } catch (const Error&) {
      }
    }
  }
  const fs::path report_dir = command.report_dir;
  io::check_output_paths({{command.out, "--out"},
                          {command.report, "--report"},
                          {report_dir.empty() ? fs::path() : report_dir / "report.png", "--report-dir's report.png"},
                          {report_dir.empty() ? fs::path() : report_dir / "report.txt", "--report-dir's report.txt"},
                          {command.save_corners, "--save-corners"},
                          {command.urdf, "--urdf"},
                          {command.export_camera, "--export-camera"}},
                         inputs);
}

/// --calib: the URDF and the camera of an existing calibration, written without calibrating.
int export_from_calibration(const CalibrateCommand& command, std::ostream& out) {
  for (const auto& [value, option] : {std::pair{&command.dataset, "--dataset"}, std::pair{&command.device, "--device"},
                                      std::pair{&command.out, "--out"}, std::pair{&command.report, "--report"},
                                      std::pair{&command.report_dir, "--report-dir"},
                                      std::pair{&command.save_corners, "--save-corners"}}) {
    if (!value->empty()) {
      throw InputError(std::string("--calib exports from an existing calibration and calibrates nothing: ") + option +
                       " belongs to a calibration (leave out --calib to calibrate)");
    }
  }
  if (command.detect_only) throw InputError("--calib and --detect-only exclude each other");
  if (command.urdf.empty() && command.export_camera.empty()) {
    throw InputError("--calib needs --urdf and/or --export-camera: what to export from " + command.calibration);
  }
  if (!command.urdf.empty()) io::check_urdf_options(command.urdf_options);
  io::check_output_paths({{command.urdf, "--urdf"}, {command.export_camera, "--export-camera"}},
                         {{command.calibration, "--calib"}});
  const io::Calibration calibration = io::read_calibration(command.calibration);
  if (!command.export_camera.empty() && calibration.camera && calibration.camera->source == "nominal") {
    throw InputError("--export-camera: " + command.calibration +
                     "'s camera is nominal (fx = the image width): nothing calibrated it, so there is none to export");
  }
  io::AtomicWrites writes;
  if (!command.urdf.empty()) writes.stage(command.urdf, io::format_urdf(calibration.model, command.urdf_options));
  if (!command.export_camera.empty()) writes.stage(command.export_camera, io::format_opencv_camera(calibration.model.camera));
  writes.commit();
  for (const std::string* written : {&command.urdf, &command.export_camera}) {
    if (!written->empty()) out << "wrote " << *written << "\n";
  }
  return kExitOk;
}

}  // namespace

int run_calibrate(const CalibrateCommand& given, std::ostream& out, std::ostream& err) {
  try {
    CalibrateCommand command = given;
    if (!command.calibration.empty()) return export_from_calibration(command, out);
    if (command.out.empty() && !command.detect_only) {
      throw InputError("--out is needed: the calibration file to write (or --detect-only to only find the board, or "
                       "--calib FILE to export from an existing calibration)");
    }
    if (command.detect_only) {
      for (const auto& [value, option] : {std::pair{&command.out, "--out"}, std::pair{&command.report, "--report"},
                                          std::pair{&command.report_dir, "--report-dir"}, std::pair{&command.urdf, "--urdf"},
                                          std::pair{&command.export_camera, "--export-camera"}}) {
        if (!value->empty()) {
          throw InputError(std::string("--detect-only finds the board and calibrates nothing, so it writes no ") + option +
                           " (only --save-corners): leave out --detect-only to calibrate");
        }
      }
    }
    if (command.detect_only && !command.device.empty()) {
      throw InputError("--detect-only checks a dataset's images; a live session (--device) calibrates what it records");
    }
    if (!command.urdf.empty()) io::check_urdf_options(command.urdf_options);
    check_paths(command);
    if ((command.overwrite || command.resume) && command.device.empty()) {
      throw InputError(std::string(command.overwrite ? "--overwrite" : "--resume") +
                       " is for a live session's --save-dataset (with --device and --camera); --dataset only reads");
    }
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
    if (command.detect_only) {
      const pipeline::DatasetDetection found = pipeline::detect_dataset(command.dataset, options);
      if (!found.input.from_images) {
        throw InputError("--detect-only finds the board in the images, and this dataset has none (or --corners-only)");
      }
      if (!command.save_corners.empty()) io::write_file_atomically(command.save_corners, io::format_corners(found.input.corners));
      out << found.input.source << "\n";
      if (!command.save_corners.empty()) out << "wrote " << command.save_corners << "\n";
      return kExitOk;
    }
    const pipeline::DatasetCalibration calibrated = pipeline::calibrate_dataset(command.dataset, options);
    const pipeline::DatasetInput& input = calibrated.input;
    for (const std::string& warning : pipeline::warnings(calibrated.result, pipeline::Interface::command_line)) {
      err << "pt_calibrate: warning: " << warning << "\n";
    }
    if (!input.from_images && !command.save_corners.empty()) throw InputError("--save-corners needs the images (not --corners-only)");

    const std::string text = report::dataset_summary(calibrated);
    // Every output prepared and staged first, then all renamed into place: a failure leaves
    // the earlier files as they were, none half-replaced.
    io::AtomicWrites writes;
    writes.stage(command.out, io::format_calibration(pipeline::calibration_record(
                                  calibrated, std::string("pt_calibrate (pantilt) ") + kVersion, io::utc_timestamp())));
    if (!command.report.empty()) writes.stage(command.report, text);
    if (!command.save_corners.empty()) writes.stage(command.save_corners, io::format_corners(input.corners));
    if (!command.urdf.empty()) writes.stage(command.urdf, io::format_urdf(calibrated.result.model, command.urdf_options));
    if (!command.export_camera.empty() && input.camera_source == io::CameraSource::nominal) {
      throw InputError("--export-camera: the calibration's camera is nominal (fx = the image width; rig.yaml gives only the "
                       "image size and corners.csv needs no camera): nothing calibrated it, so there is none to export");
    }
    if (!command.export_camera.empty()) writes.stage(command.export_camera, io::format_opencv_camera(calibrated.result.model.camera));
    if (!command.report_dir.empty()) report::stage_dataset_report(writes, command.report_dir, calibrated, text);
    writes.commit();
    out << text << "wrote " << command.out << "\n";
    // Every output announced, as it is named on the command line.
    for (const std::string* written : {&command.report, &command.save_corners, &command.urdf, &command.export_camera}) {
      if (!written->empty()) out << "wrote " << *written << "\n";
    }
    if (!command.report_dir.empty()) out << "wrote " << command.report_dir << "/report.png and report.txt\n";
    return kExitOk;
  } catch (const device::DeviceError& e) {
    err << "pt_calibrate: " << e.what() << "\n";
    return kExitDevice;
  } catch (const Cancelled& e) {
    err << "pt_calibrate: interrupted: " << e.what() << "\n";
    if (!given.device.empty()) {
      err << "pt_calibrate: run the same command with --resume to continue the session (the frames kept are not "
             "captured again), or calibrate what there is with --dataset " << given.save_dataset << "\n";
    }
    err << "pt_calibrate: nothing was calibrated or written (--out)\n";
    return kExitInterrupted;
  } catch (const pipeline::StrictError& e) {
    err << "pt_calibrate: " << e.what() << "\npt_calibrate: nothing was written (--strict)\n";
    return kExitStrict;
  } catch (const std::exception& e) {
    err << "pt_calibrate: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace pantilt::apps
