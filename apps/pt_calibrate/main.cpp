// pt_calibrate's command line (CLI11); the work is in calibrate_command.cpp.
#include <iostream>

#include "common/cli.hpp"
#include "pantilt/version.hpp"
#include "pt_calibrate/calibrate_command.hpp"

namespace {

void set_interrupted(int) { pantilt::apps::interrupted = true; }

}  // namespace

int main(int argc, char** argv) {
  pantilt::apps::CalibrateCommand c;
  CLI::App app{
      "pt_calibrate: calibrates a pan-tilt rig from a checkerboard sweep: both rotation axes\n"
      "(direction and position in the rest camera frame) and both servos' pulse-to-angle maps,\n"
      "with their 1-sigma uncertainties. Reads a dataset directory (rig.yaml, frames.csv, the\n"
      "colour and depth images, or corners.csv: the 3D corners per frame) and writes the\n"
      "calibration file. With images, the board's corners are found in every frame (in parallel,\n"
      "progress on a terminal), put in one order, and taken to 3D from the depth image (rgbd) or\n"
      "from the board's pose by PnP (rgb, a plain webcam); frames where the board is not found or\n"
      "is cut off are skipped with a warning.\n"
      "Methods (auto, the default: bundle for images, rigid for corners.csv): rigid (the board\n"
      "turns rigidly about each axis; a maximum-likelihood\n"
      "fit of both axes, one angle per servo move and the corners, then the servo gains and\n"
      "backlash), refined (rigid, then the axes, the servo maps and the corners fitted together,\n"
      "each move's angle tied to its servo's map by the servo's own scatter), joint (the paper's\n"
      "plane-and-circle model fitted geometrically), linear (the paper's closed form). joint and\n"
      "linear take the servo angles as commanded. bundle (images only): rigid, then the fit of what the\n"
      "camera measured, every corner's pixel (and on RGB-D its depth), through the whole rig and the\n"
      "camera (its intrinsics held, or refined with --intrinsics refine); the board's corners from its\n"
      "geometry. Frames may see the board at several places (frames.csv's station column).\n"
      "Live session: with --device PORT --camera SOURCE --save-dataset DIR the rig sweeps itself\n"
      "first: the rest pose (the board must be in view there), pan end to end, tilt end to end, each\n"
      "sweep's later poses reached from below (backlash), --mixed-frames diagonal poses toward the\n"
      "image's corners, then any further --stations; a --settle time after each move, a frame\n"
      "at each pose, the dataset written as it goes (so the session can be calibrated again\n"
      "offline); then that dataset is calibrated. Ranges not given are chosen from the rest frame:\n"
      "the turn an ideal rig could make either way with the whole board in view, times 0.85.\n"
      "Camera sources: sim:PRESET[:SEED] (the synthetic rig at the pose pt_fwsim's measured pulse\n"
      "widths imply; with pt_fwsim --link PATH and --device PATH it reads PATH.widths), openni2[:URI]\n"
      "(an RGB-D device, when built with libopenni2-dev), or an OpenCV VideoCapture index, path or\n"
      "URL (RGB). Real cameras need --rig rig.yaml: the image size (and the intrinsics when known), board\n"
      "and nominal servos; --camera-file takes the intrinsics from OpenCV's or ROS's calibration file, and\n"
      "without either the sweep's corners estimate them (--intrinsics).\n"
      "Exit codes: 0 written; 2 bad input or a failed fit (the reason on stderr; no calibration\n"
      "written); 4 the board failed during a live session; 5 --strict and a warning (nothing written);\n"
      "130 interrupted (Ctrl-C: it says what a session's dataset keeps; --resume continues it).",
      "pt_calibrate"};
  app.set_version_flag("--version", std::string("pt_calibrate (pantilt) ") + pantilt::kVersion);
  app.add_option("--dataset", c.dataset, "Dataset directory (see docs/dataset-format.md); not with --device");
  app.add_option("--out", c.out, "Calibration file to write (atomically); needed unless --detect-only or --calib");
  app.add_option("--calib", c.calibration,
                 "An existing calibration file to export from, without calibrating again: with --urdf and/or "
                 "--export-camera (and --urdf-prefix, --urdf-effort, --urdf-velocity)");
  app.add_flag("--detect-only", c.detect_only,
               "Only find the board in the images and report what was found (and with --save-corners write the "
               "corners), without calibrating: to check a camera set-up, the board size, the lighting");
  app.add_option("--method", c.choices.method,
                 "bundle (the whole rig fitted to the corners' pixels), rigid (to their 3D positions), refined "
                 "(rigid, then the servo maps as aiming uses them), joint or linear (the paper's), or auto (bundle "
                 "for the images, rigid for a corners.csv)")
      ->capture_default_str();
  app.add_option("--intrinsics", c.choices.intrinsics,
                 "The camera: fixed (as rig.yaml or --camera-file gives it), refine (given, then fx, fy, cx, cy, k1, "
                 "k2, p1, p2 fitted with the rig by --method bundle, each with its 1-sigma), estimate (from the sweep's "
                 "corners by OpenCV's calibrateCamera, then refined by bundle, held by the other methods), or auto "
                 "(fixed when rig.yaml gives fx, fy, cx, cy; estimate when its camera gives only width and height)")
      ->capture_default_str();
  app.add_option("--servo-maps", c.choices.servo_maps,
                 "Each servo's pulse-to-angle map: curve (a line, bent by a curve of up to 4 terms where the sweep's "
                 "moves show a bow or ripple, the terms chosen by AICc; docs/calibration-file.md) or line")
      ->capture_default_str();
  app.add_option("--report", c.report, "Also write the printed summary to this file");
  app.add_option("--report-dir", c.report_dir,
                 "Also write report.png (the rest frame with the corners, the fitted sweeps of five corners over "
                 "the observed ones, both axes; the residuals per frame and their histogram; the residuals across "
                 "and along the viewing ray against range with the noise model) and report.txt here");
  app.add_option("--noise", c.choices.noise,
                 "Noise model of the corners: auto (learned from the fit's residuals: lateral in px and mm, "
                 "depth constant and growing with z^2; the bundle method learns its pixels' and depths' own; PnP "
                 "corners carry their own covariances, whose scale, the pixel noise, is learned from the poses' "
                 "reprojection; printed and recorded in the file), rgbd (time-of-flight depth noise 1.5 - 0.5 z + "
                 "0.3 z^2 mm along the viewing ray, --pixel-sigma across it) or isotropic (--sigma-mm)")
      ->capture_default_str();
  app.add_option("--pixel-sigma", c.choices.pixel_sigma_px, "Corner detection noise in px: rgbd, the lateral part of the noise model; rgb (PnP), the "
                 "scale of each corner's covariance; auto, where the learned pixel noise starts")
      ->capture_default_str();
  app.add_option("--sigma-mm", c.choices.sigma_mm, "isotropic: noise of each coordinate in mm")->capture_default_str();
  app.add_option("--mode", c.choices.mode,
                 "Images: rgbd (3D from the depth images), rgb (PnP with the known board; each corner's "
                 "covariance from the pose's), or auto (rgbd when every frame has a depth image)")
      ->capture_default_str();
  app.add_flag("--corners-only", c.choices.corners_only, "Calibrate from corners.csv even when the dataset has images");
  app.add_option("--save-corners", c.save_corners,
                 "Also write the 3D corners found in the images to this file (corners.csv format)");
  app.add_option("--urdf", c.urdf,
                 "Also write the calibrated rig as URDF (pan and tilt revolute joints with the calibrated axes, "
                 "origins and limits, and the camera's optical frame) for ROS tools, in REP 103 axes: "
                 "base_link -> pan_link -> tilt_link -> camera_link -> camera_optical_frame");
  app.add_option("--urdf-prefix", c.urdf_options.prefix,
                 "Put before every URDF link and joint name (left_ gives left_base_link), for two rigs in one robot");
  app.add_option("--urdf-effort", c.urdf_options.effort_n_m,
                 "The URDF joints' effort limit in N m (about 1 for an MG996R-class servo, 0.2 for an SG90)")
      ->capture_default_str();
  app.add_option("--urdf-velocity", c.urdf_options.velocity_rad_s,
                 "The URDF joints' velocity limit in rad/s (a hobby servo: 5-10, from 0.1-0.2 s per 60 deg)")
      ->capture_default_str();
  app.add_option("--camera-file", c.choices.camera_file,
                 "The camera's intrinsics instead of rig.yaml's, from the files calibration tools write: OpenCV's "
                 "(cv::FileStorage YAML, as its calibration sample writes) or ROS camera_info YAML; the image size "
                 "must be rig.yaml's. A live session writes them into its rig.yaml");
  app.add_option("--export-camera", c.export_camera,
                 "Also write the camera the calibration used in OpenCV's FileStorage YAML (%YAML:1.0, !!opencv-matrix), "
                 "for OpenCV tools and cv2.FileStorage");
  app.add_option("--threads", c.choices.threads, "Frames processed in parallel (0: one per core)")->capture_default_str();
  app.add_flag("--strict", c.choices.strict,
               "Any warning is an error: a frame left out, a misfit, a held quantity named, a move left out of a servo "
               "map; nothing is written and the exit code is 5 (for scripts and CI of your own rig)");
  CLI::Option_group* live = app.add_option_group("Live session", "The rig sweeps itself, then the dataset is calibrated");
  live->add_option("--device", c.device, "Serial port of the board (or pt_fwsim's pty): run a live session");
  live->add_option("--camera", c.camera, "sim:PRESET[:SEED], openni2[:URI], or a VideoCapture index, path or URL");
  live->add_option("--save-dataset", c.save_dataset,
                   "Dataset directory the session writes (new or empty; see --overwrite and --resume)");
  live->add_flag("--overwrite", c.overwrite,
                 "Replace the dataset in --save-dataset (only a dataset's files: a directory holding anything else "
                 "is refused)");
  live->add_flag("--resume", c.resume,
                 "Continue the interrupted session that wrote --save-dataset, with the same options: its frames are "
                 "kept, the rest captured (the board where it was at the station in progress)");
  live->add_option("--rig", c.rig, "rig.yaml: camera intrinsics, board, nominal servos (real cameras; sim knows its own)");
  live->add_option("--pan-range", c.pan_range, "MIN_US,MAX_US of the pan sweep, or auto (from the rest frame)")
      ->capture_default_str();
  live->add_option("--tilt-range", c.tilt_range, "MIN_US,MAX_US of the tilt sweep, or auto")->capture_default_str();
  live->add_option("--pan-frames", c.pan_frames, "Frames of the pan sweep")->capture_default_str();
  live->add_option("--tilt-frames", c.tilt_frames, "Frames of the tilt sweep")->capture_default_str();
  live->add_option("--mixed-frames", c.mixed_frames,
                   "Diagonal poses after the cross, both servos moved, so that the board visits the image's corners "
                   "(what lens distortion needs; 0: none)")
      ->capture_default_str();
  live->add_option("--stations", c.stations,
                   "Board placements: after the first sweep, for each further one the session asks for the board "
                   "to be placed again (odd stations to the right, even ones to the left), finds it by turning pan "
                   "outward, and sweeps it; neighbouring stations must share about 10 deg of pan travel")
      ->capture_default_str();
  live->add_option("--placements", c.placements,
                   "Board placements after the stations (0..3), each asked for in turn: nearer (about half the "
                   "distance, or as near as the board at rest shows it can come wholly in view; 1.5x farther "
                   "where that is not nearer than 0.8), then turned about 45 deg one way and the other, each swept from rest as the "
                   "first. What --intrinsics estimate needs to tell the focal length from the board's distance: "
                   "with all three the axes' points come within 1.2x of their error with the camera known")
      ->capture_default_str();
  live->add_flag("--yes", c.yes, "Do not wait for Enter before each further station (scripts; sim cameras move their own board)");
  live->add_option("--settle", c.settle_s, "Seconds to wait after the board reports a move settled")->capture_default_str();
  live->add_option("--sim-widths", c.sim_widths, "sim camera: pt_fwsim's widths file (default: DEVICE.widths)");
  live->add_option("--banner-timeout", c.banner_timeout_s, "Seconds to wait for the board's banner after opening the port")
      ->capture_default_str();
  if (const auto exit_code = pantilt::apps::parse_or_exit_code(app, argc, argv)) return *exit_code;
  pantilt::apps::on_interrupt(set_interrupted);
  return pantilt::apps::run_calibrate(c, std::cout, std::cerr);
}
