// pt_sim's command line (CLI11); the work is in sim_command.cpp.
#include <iostream>

#include "common/cli.hpp"
#include "pantilt/version.hpp"
#include "pt_sim/sim_command.hpp"

int main(int argc, char** argv) {
  pantilt::apps::SimCommand c;
  CLI::App app{
      "pt_sim: a synthetic pan-tilt rig with known truth. Runs a calibration sweep (the rest\n"
      "frame, pan end to end, tilt end to end, then any diagonal poses) on a rig whose axes are skewed and offset and\n"
      "whose servos have gain errors, backlash, deadband and jitter, and writes what a real rig\n"
      "would record: rig.yaml, frames.csv, corners.csv (3D corners), colour and 16-bit depth\n"
      "PNGs, plus truth.yaml (the true calibration and servo behaviour). Presets:\n"
      "  paper   the paper's set-up: its Table 1 axes, Kinect v2 1920x1080, 7 x 10 corners of\n"
      "          100 mm at 2 m, 28 pan and 10 tilt frames after the rest frame, RGB-D;\n"
      "  desk    a webcam rig: 1280x720, 9 x 6 corners of 25 mm at 0.7 m, RGB only;\n"
      "  webcam  desk with a wide lens: about 90 deg across, strong barrel distortion (k1 -0.27),\n"
      "          9 x 6 corners of 30 mm at 0.6 m, 8 diagonal poses, RGB only;\n"
      "  random  a random plausible rig for the seed;\n"
      "  random-webcam  a random webcam with a strong lens for the seed: fx 560-760 on 1280x720,\n"
      "          k1 -0.30 to -0.18 with k2 and tangential terms, a random board at 0.35-1.2 m\n"
      "          turned up to 25 deg, 8 diagonal poses, RGB only (with --no-intrinsics: a webcam\n"
      "          nobody calibrated).\n"
      "Unset options keep the preset's value. Exit codes: 0 written; 2 bad input or a failed write\n"
      "(nothing is left behind).",
      "pt_sim"};
  app.set_version_flag("--version", std::string("pt_sim (pantilt) ") + pantilt::kVersion);
  app.add_option("--preset", c.preset, "paper, desk, webcam, random or random-webcam")
      ->required()
      ->check(pantilt::apps::one_of({"paper", "desk", "webcam", "random", "random-webcam"}));
  app.add_option("--seed", c.seed, "Seed of every random part (same seed, same bytes): 0 to 2^64-1")
      ->check(pantilt::apps::kNotNegative)
      ->capture_default_str();
  app.add_option("--out", c.out, "Dataset directory to create (must not exist, or be empty)")->required();
  app.add_flag("--no-images", c.no_images, "Write corners.csv but no images (fast)");
  app.add_flag("--no-intrinsics", c.no_intrinsics,
               "rig.yaml gives only the image size, not fx, fy, cx, cy and the distortion (truth.yaml has them): "
               "a camera nobody calibrated, whose sweep must estimate it. Without depth there are no 3D corners "
               "then (PnP needs the camera): no corners.csv, and the images are needed");
  app.add_option("--threads", c.threads, "Frames rendered in parallel (0: one per core)")->capture_default_str();
  auto* frames = app.add_option_group("frames");
  frames->add_option("--pan-frames", c.pan_frames, "Frames in the pan sweep (paper 28, desk 21)");
  frames->add_option("--tilt-frames", c.tilt_frames, "Frames in the tilt sweep (paper 10, desk 10)");
  frames->add_option("--mixed-frames", c.mixed_frames,
                     "Diagonal poses after the cross, both servos moved, so that the board visits the\n"
                     "image's corners (webcam 8, others 0)");
  frames->add_option("--stations", c.stations,
                     "Board placements (default 1): each further one turned about the pan axis past the last one's\n"
                     "pan range, right then left, sharing 10 deg of it, and swept as the first (frames.csv's station)");
  frames->add_option("--tilt-stations", c.tilt_stations,
                     "Further placements after those (default 0): the board turned about the tilt axis past station\n"
                     "0's tilt range, up then down, sharing 10 deg of it, and swept as the first");
  frames->add_option("--placements", c.placements,
                     "Further placements after those, each DISTANCE_FACTOR:TURN_DEG (e.g. 0.6:0,1:45): the board's\n"
                     "centre at that factor of its distance, the board turned that much about its own vertical, swept\n"
                     "as the first from rest. Other distances and angles are what a camera\n"
                     "calibrated from the sweep (--intrinsics estimate) needs to tell its focal length from distance");
  auto* noise = app.add_option_group("sensor");
  noise->add_flag("--noise-free", c.noise_free,
                  "Switch off every sensor imperfection and servo error except the gain error (for tests)");
  noise->add_option("--pixel-sigma", c.pixel_sigma_px, "Corner detection noise, px (paper 0.1, desk 0.05)");
  noise->add_flag("--no-depth-noise", c.no_depth_noise, "No axial depth noise (default: 1.5 - 0.5 z + 0.3 z^2 mm)");
  noise->add_option("--depth-noise", c.depth_noise,
                    "The corners' depth noise law: kinect (1.5 - 0.5 z + 0.3 z^2 mm, the default), constant (2 mm),\n"
                    "quadratic (0.6 z^2 mm: twice Kinect's z^2 rate) or isotropic (1 mm on each coordinate of the 3D\n"
                    "corner instead of depth noise)");
  noise->add_flag("--no-flying-pixels", c.no_flying_pixels, "No mixed depth at depth edges");
  noise->add_flag("--integer-depth", c.integer_depth,
                  "Read corner depth at the integer pixel, as the paper's Kinect SDK conversion did");
  noise->add_option("--holes", c.holes, "Blobs of missing depth per frame (paper 3)");
  noise->add_option("--dark-dropout", c.dark_dropout, "Probability that a dark square reads no depth (default 0)");
  noise->add_option("--image-noise", c.image_noise, "Colour image noise, grey levels (default 2)");
  noise->add_option("--blur", c.blur_px, "Colour image blur sigma, px (default 1.0)");
  auto* servo = app.add_option_group("servos");
  servo->add_option("--pan-gain-error-pct", c.pan_gain_error_pct, "True pan gain vs nominal, % (paper +3)");
  servo->add_option("--tilt-gain-error-pct", c.tilt_gain_error_pct, "True tilt gain vs nominal, % (paper -2)");
  servo->add_option("--backlash-us", c.backlash_us, "Backlash of both servos, us (paper 3, desk 4)");
  servo->add_option("--deadband-us", c.deadband_us, "Deadband of both servos, us (paper 1, desk 2)");
  servo->add_option("--jitter-us", c.jitter_us, "Pulse jitter of both servos, us (paper 0.3, desk 0.5)");
  servo->add_option("--servos", c.servos,
                    "The true servo maps' shape: preset (the preset's own bend), straight (lines at their gain at\n"
                    "rest, after --*-gain-error-pct) or s-shaped (S-shaped bends over the travel, which a sweep of\n"
                    "the centre barely sees; as pt_eval --servos)")
      ->capture_default_str();
  if (const auto exit_code = pantilt::apps::parse_or_exit_code(app, argc, argv)) return *exit_code;
  return pantilt::apps::run_sim(c, std::cout, std::cerr);
}
