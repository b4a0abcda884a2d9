// pt_eval: the paper's targeting experiment (its section 4) on the synthetic rig, for each
// preset and method over several seeds (pantilt::eval).
#include "pt_eval/eval_command.hpp"

#include <algorithm>

#include <unistd.h>

#include <filesystem>
#include <functional>
#include <ostream>
#include <sstream>

#include "common/parse.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/eval/chart.hpp"
#include "pantilt/eval/targeting.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::apps {
namespace {

std::vector<eval::Method> methods_from(const std::string& list) {
  std::vector<eval::Method> methods;
  std::istringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    const eval::Method method = eval::method_from_string(name);
    if (std::find(methods.begin(), methods.end(), method) != methods.end()) {
      throw InputError("--methods names " + name + " twice: each method is one column of the table");
    }
    methods.push_back(method);
  }
  if (methods.empty()) throw InputError("--methods names no method");
  return methods;
}

}  // namespace

int run_eval(const EvalCommand& command, std::ostream& out, std::ostream& err) {
  try {
    if (command.seeds < 1) throw InputError("--seeds must be at least 1");
    eval::ExperimentOptions options;
    options.methods = methods_from(command.methods);
    options.seeds.clear();
    for (int k = 0; k < command.seeds; ++k) options.seeds.push_back(command.first_seed + unsigned(k));
    if (!command.pixel.empty()) {
      const std::vector<double> uv = parse_numbers(command.pixel, 2, "--pixel");
      options.pixel = Eigen::Vector2d(uv[0], uv[1]);
    }
    options.threads = command.threads;
    options.targets = eval::target_set_from_string(command.targets);
    if (command.stations < 0) throw InputError("--stations must be at least 1 (0: each preset's own)");
    if (command.stations > 0) options.stations = command.stations;
    if (command.tilt_stations < -1) throw InputError("--tilt-stations must be at least 0");
    if (command.tilt_stations >= 0) options.tilt_stations = command.tilt_stations;
    try {
      options.servo_shape = command.straight_servos ? sim::ServoShape::straight : sim::servo_shape_from_string(command.servos);
    } catch (const InputError& e) {
      throw InputError(std::string("--servos: ") + e.what());
    }
    std::vector<std::string> presets = command.presets;
    if (presets.empty() && command.datasets.empty()) presets.push_back("paper");
    for (const std::string& preset : presets) {  // checked before the work
      const PinholeCamera& camera = sim::scenario_by_name(preset, 1).truth.camera;
      if (options.pixel && !(options.pixel->x() >= 0 && options.pixel->y() >= 0 && options.pixel->x() <= camera.width - 1 &&
                             options.pixel->y() <= camera.height - 1)) {
        throw InputError("--pixel " + command.pixel + " lies outside preset " + preset + "'s " + std::to_string(camera.width) +
                         " x " + std::to_string(camera.height) + " image");
      }
    }
    if (!command.out_dir.empty()) std::filesystem::create_directories(command.out_dir);

    // Each run: its name (for the progress and the files), and how to make it.
    std::vector<std::pair<std::string, std::function<eval::Experiment()>>> runs;
    for (const std::string& preset : presets) {
      runs.emplace_back(preset, [&options, preset] { return eval::run_experiment(preset, options); });
    }
    for (const std::string& dataset : command.datasets) {
      const std::string name = std::filesystem::path(dataset).lexically_normal().filename().string();
      runs.emplace_back(name.empty() ? "dataset" : name,
                        [&options, dataset] { return eval::run_experiment_on_dataset(dataset, options); });
    }
    for (const auto& [name, run] : runs) {
      if (::isatty(STDERR_FILENO) != 0) {
        options.progress = [&err, name = name](int done, int total) {
          err << "\rpt_eval: " << name << ": seed " << done << "/" << total << (done == total ? "\n" : "") << std::flush;
        };
      }
      const eval::Experiment experiment = run();
      const std::string table = eval::format_markdown(experiment);
      out << table << "\n";
      if (!command.out_dir.empty()) {
        const std::filesystem::path base = std::filesystem::path(command.out_dir) / name;
        io::write_file_atomically(base.string() + ".md", table);
        io::write_file_atomically(base.string() + ".csv", eval::format_csv(experiment));
        eval::write_targeting_chart(base.string() + ".png", experiment);
        out << "wrote " << base.string() << ".md, .csv and .png\n\n";
      }
    }
    return kExitOk;
  } catch (const std::exception& e) {
    err << "pt_eval: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace pantilt::apps
