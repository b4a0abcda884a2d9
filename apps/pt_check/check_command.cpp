// pt_check: the paper's targeting experiment on the user's own rig, measured by its camera
// (pantilt::eval::check_aim), printed as pt_eval prints its tables.
#include "pt_check/check_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>

#include "common/live_rig.hpp"
#include "common/parse.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/eval/chart.hpp"
#include "pantilt/eval/check.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/calibration_file.hpp"

namespace pantilt::apps {

std::atomic<bool> check_interrupted{false};

namespace {

/// The option checks that need no file or hardware. Throws InputError.
void check_options(const CheckCommand& command) {
  if (command.calibration.empty() || command.device.empty() || command.camera.empty()) {
    throw InputError("--calib, --device and --camera are needed: the calibration to check, the board and the camera");
  }
  if (!(std::isfinite(command.settle_s) && command.settle_s >= 0.0)) throw InputError("--settle must be at least 0 s");
  if (command.rest_looks < 1 || command.rest_looks > 100) throw InputError("--rest-looks must be 1..100");
  if (command.targets < 0) throw InputError("--targets must be at least 0 (0: every corner)");
  if (!(std::isfinite(command.tolerance_px) && command.tolerance_px >= 0.0)) throw InputError("--tolerance must be at least 0 px");
  if (command.looks < 1 || command.looks > 100) throw InputError("--looks must be 1..100");
}

}  // namespace

int run_check(const CheckCommand& command, std::ostream& out, std::ostream& err) {
  try {
    check_options(command);
    const io::Calibration calibration = io::read_calibration(command.calibration);
    eval::CheckOptions options;
    if (!command.pixel.empty()) {
      const std::vector<double> uv = parse_numbers(command.pixel, 2, "--pixel");
      const PinholeCamera& c = calibration.model.camera;
      if (!(uv[0] >= 0 && uv[1] >= 0 && uv[0] <= c.width - 1 && uv[1] <= c.height - 1)) {
        throw InputError("--pixel " + command.pixel + " lies outside the calibration's " + std::to_string(c.width) + " x " +
                         std::to_string(c.height) + " image");
      }
      options.pixel = Eigen::Vector2d(uv[0], uv[1]);
    }
    options.settle_s = command.settle_s;
    options.rest_looks = command.rest_looks;
    options.max_targets = command.targets;
    if (command.correct) options.closed_loop = capture::ClosedLoopOptions{command.tolerance_px, command.looks};
    options.log = [&err](const std::string& line) { err << "pt_check: " << line << std::endl; };
    options.cancelled = [] { return check_interrupted.load(); };

    LiveRigOptions live_options;
    live_options.camera = command.camera;
    live_options.rig = command.rig;
    live_options.device = command.device;
    live_options.sim_widths = command.sim_widths;
    live_options.banner_timeout_s = command.banner_timeout_s;
    LiveRig live = open_camera_and_rig(live_options);
    const PinholeCamera& calibrated = calibration.model.camera;
    if (live.rig.camera.width != calibrated.width || live.rig.camera.height != calibrated.height) {
      throw InputError(command.calibration + ": the calibration's camera is " + std::to_string(calibrated.width) + " x " +
                       std::to_string(calibrated.height) + ", the camera's images " + std::to_string(live.rig.camera.width) +
                       " x " + std::to_string(live.rig.camera.height) + ": is this the camera it calibrated?");
    }
    const std::unique_ptr<device::ServoLink> link = open_board(live_options);
    err << "pt_check: " << link->firmware() << " on " << command.device << ", camera " << live.opened.camera->description()
        << ", calibration " << command.calibration << std::endl;

    const eval::CheckResult result = eval::check_aim(*link, *live.opened.camera, calibration.model, live.rig, options);
    const eval::Experiment experiment = result.experiment(command.calibration + ", checked live");
    std::string table = eval::format_markdown(experiment);
    // (the log printed the warnings as they were found; check.md keeps them beside the figures)
    if (!result.warnings.empty()) {
      table += "\nWarnings (the figures above may not be the calibration's):\n";
      for (const std::string& w : result.warnings) table += "- " + w + "\n";
    }
    out << table;
    if (command.correct) {
      double looks = 0.0, seconds = 0.0;
      for (std::size_t k = 0; k < result.looks.size(); ++k) {
        looks += result.looks[k];
        seconds += result.looks_s[k];
      }
      const double n = double(std::max<std::size_t>(result.looks.size(), 1));
      char line[200];
      std::snprintf(line, sizeof line, "\nClosed loop (--tolerance %g px, --looks %d): %.2f looks and %.2f s a target.\n",
                    command.tolerance_px, command.looks, looks / n, seconds / n);
      out << line;
    }
    for (const eval::UnseenTarget& u : result.unseen) {
      err << "pt_check: warning: target " << u.target << " (row " << u.target / live.rig.board.cols << ", col "
          << u.target % live.rig.board.cols << ") was not measured: " << u.reason << "\n";
    }
    if (result.metrics.targets == 0) throw InputError("no target was measured: nothing to report");
    if (!command.out_dir.empty()) {
      std::filesystem::create_directories(command.out_dir);
      const std::filesystem::path base = std::filesystem::path(command.out_dir) / "check";
      io::write_file_atomically(base.string() + ".md", table);
      io::write_file_atomically(base.string() + ".csv", eval::format_check_csv(result));
      eval::write_targeting_chart(base.string() + ".png", experiment);
      out << "wrote " << base.string() << ".md, .csv (per target) and .png\n";
    }
    return kExitOk;
  } catch (const device::DeviceError& e) {
    err << "pt_check: " << e.what() << "\n";
    return kExitDevice;
  } catch (const Cancelled& e) {
    err << "pt_check: interrupted: " << e.what() << "; nothing was written\n";
    return kExitInterrupted;
  } catch (const std::exception& e) {
    err << "pt_check: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace pantilt::apps
