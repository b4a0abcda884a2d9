// pt_eval's work, apart from its command line: the targeting experiment on presets, its tables,
// CSV and chart.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace pantilt::apps {

struct EvalCommand {
  std::vector<std::string> presets;   ///< empty, and no datasets: paper
  std::vector<std::string> datasets;  ///< datasets with truth.yaml
  int seeds = 5;                    ///< seeds 1..N (with --first-seed)
  unsigned first_seed = 1;
  std::string methods = "ideal,paper,pantilt,oracle";
  std::string pixel;                ///< "U,V"; empty: the principal point
  std::string targets = "board";    ///< board, wide or full (eval::TargetSet)
  int stations = 0;                 ///< the presets' board stations; 0: each preset's own
  int tilt_stations = -1;           ///< further stations turned about tilt; -1: each preset's own
  bool straight_servos = false;     ///< the presets' servos without their bend (--servos straight)
  std::string servos = "preset";    ///< the presets' true servo maps: preset, straight or s-shaped
  std::string out_dir;              ///< optional: NAME.md, NAME.csv and NAME.png written here (NAME: the preset or the dataset's folder)
  unsigned threads = 0;
};

/// Returns the exit code: 0 done; 2 bad input or a failure (nothing is left half-written).
int run_eval(const EvalCommand& command, std::ostream& out, std::ostream& err);

}  // namespace pantilt::apps
