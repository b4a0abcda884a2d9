// pt_eval's command line (CLI11); the work is in eval_command.cpp.
#include <iostream>

#include "common/cli.hpp"
#include "pantilt/version.hpp"
#include "pt_eval/eval_command.hpp"

int main(int argc, char** argv) {
  pantilt::apps::EvalCommand c;
  CLI::App app{
      "pt_eval: the paper's targeting experiment (Byun et al. 2018, section 4) on the synthetic rig.\n"
      "For each seed the rig is calibrated from its sweep, then aimed at each of the board's corners\n"
      "as measured at the rest pose: the aim's pulses (on the firmware's 0.5 us step) move the true\n"
      "rig, with its servos' gain error, backlash, deadband and jitter; the camera then sees where the\n"
      "target landed: the pixel error from the requested pixel, and the 3D error of the target in the\n"
      "new camera frame (from depth, or PnP on an RGB-only rig) against the point the aim predicted.\n"
      "Methods: ideal (axes through the optical centre, datasheet gains, closed form: the SPCM-style\n"
      "baseline), paper (the linear estimator with the angles as commanded, Jacobian-transpose aim),\n"
      "pantilt (the refined estimator with the servos' backlash and bending maps, Newton aim, each pose\n"
      "reached from below), oracle (the true rig's axes and servo maps, aimed the same way: what a\n"
      "perfect calibration gives with the same servos); and, when asked for, pantilt-line (pantilt\n"
      "with every servo map held straight).\n"
      "--targets wide or full aims at points instead of the board's corners: over the pan and tilt the\n"
      "sweep reached (wide), or over 0.61 of each servo's travel (full: the paper's rig pan +-55 deg,\n"
      "tilt +-27 deg), 60 of them at 0.6 to 2.25 times the board's distance, each measured as a lone\n"
      "point is (its pixel, and its 3D from depth; an RGB-only rig's 3D is its true position).\n"
      "--stations N sweeps N board placements (pt_sim --stations): what covers the full range.\n"
      "Prints a Markdown table per preset or dataset: RMSE of the L2 norms and the mean absolute\n"
      "error per axis, in px and mm, mean +- sd over the seeds; under it, how pantilt's predicted\n"
      "1-sigma errors compare with the observed (RMS over RMS). --out-dir also writes NAME.md,\n"
      "NAME.csv (every run) and NAME.png (a bar chart like the paper's Figure 4), NAME the preset\n"
      "or the dataset's folder.\n"
      "Exit codes: 0 done; 2 bad input or a failure (the reason on stderr).",
      "pt_eval"};
  app.set_version_flag("--version", std::string("pt_eval (pantilt) ") + pantilt::kVersion);
  app.add_option("--preset", c.presets,
                 "Synthetic rig(s): paper (RGB-D), desk (RGB only), webcam (RGB only, a wide distorting lens), random; repeat for several (default: paper)");
  app.add_option("--dataset", c.datasets,
                 "A dataset with truth.yaml (pt_sim's, or a live session's with a sim: camera): each method calibrates "
                 "from it (its images, or corners.csv), then the rig truth.yaml describes is aimed; --seeds vary the "
                 "targeting's draws only. Where its rig.yaml gives no intrinsics (pt_sim --no-intrinsics), pantilt and "
                 "pantilt-line fit the camera with the rig from the images as pt_calibrate does, with --targets wide "
                 "or full and --methods from pantilt, pantilt-line, oracle. Repeat for several");
  app.add_option("--seeds", c.seeds, "Number of seeds (rigs' noise and servo draws) per preset")->capture_default_str();
  app.add_option("--first-seed", c.first_seed, "The first seed; the others follow it")
      ->check(pantilt::apps::kNotNegative)
      ->capture_default_str();
  app.add_option("--methods", c.methods, "Comma-separated methods to compare, in table order")->capture_default_str();
  app.add_option("--pixel", c.pixel, "U,V: the pixel each target should land on (default: the principal point)");
  app.add_option("--targets", c.targets, "What to aim at: board (the paper's targets), wide (points over the swept range) or full (over the working range)")
      ->capture_default_str();
  app.add_option("--stations", c.stations,
                 "Board stations of the presets' sweeps (0: each preset's own, one); a dataset has its own")
      ->capture_default_str();
  app.add_option("--tilt-stations", c.tilt_stations,
                 "Further board stations turned about the tilt axis, above then below (pt_sim --tilt-stations): what "
                 "covers tilt's range");
  app.add_option("--servos", c.servos,
                 "The presets' true servo maps: preset (each preset's own bend), straight (lines at their gain at "
                 "rest) or s-shaped (S-shaped bends over the travel, which a sweep of the centre barely sees)")
      ->capture_default_str();
  app.add_flag("--straight-servos", c.straight_servos, "The same as --servos straight");
  app.add_option("--out-dir", c.out_dir, "Also write NAME.md, NAME.csv and NAME.png here");
  app.add_option("--threads", c.threads, "Seeds run in parallel (0: one per core)")->capture_default_str();
  if (const auto exit_code = pantilt::apps::parse_or_exit_code(app, argc, argv)) return *exit_code;
  return pantilt::apps::run_eval(c, std::cout, std::cerr);
}
