// pt_eval: the paper's targeting experiment (its section 4) on the synthetic rig, for each
// preset and method over several seeds (pantilt::eval).
#include "pt_eval/eval_command.hpp"

#include <unistd.h>

#include <filesystem>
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
  while (std::getline(in, name, ',')) methods.push_back(eval::method_from_string(name));
  if (methods.empty()) throw InputError("--methods names no method");
  return methods;
}

}  // namespace

int run_eval(const EvalCommand& command, std::ostream& out, std::ostream& err) {
  try {
    if (command.seeds < 1) throw InputError("--seeds must be at least 1");
    if (command.presets.empty()) throw InputError("--preset names no preset");
    eval::ExperimentOptions options;
    options.methods = methods_from(command.methods);
    options.seeds.clear();
    for (int k = 0; k < command.seeds; ++k) options.seeds.push_back(command.first_seed + unsigned(k));
    if (!command.pixel.empty()) {
      const std::vector<double> uv = parse_numbers(command.pixel, 2, "--pixel");
      options.pixel = Eigen::Vector2d(uv[0], uv[1]);
    }
    options.threads = command.threads;
    for (const std::string& preset : command.presets) sim::scenario_by_name(preset, 1);  // checked before the work
    if (!command.out_dir.empty()) std::filesystem::create_directories(command.out_dir);

    for (const std::string& preset : command.presets) {
      if (::isatty(STDERR_FILENO) != 0) {
        options.progress = [&err, &preset](int done, int total) {
          err << "\rpt_eval: " << preset << ": seed " << done << "/" << total << (done == total ? "\n" : "") << std::flush;
        };
      }
      const eval::Experiment experiment = eval::run_experiment(preset, options);
      const std::string table = eval::format_markdown(experiment);
      out << table << "\n";
      if (!command.out_dir.empty()) {
        const std::filesystem::path base = std::filesystem::path(command.out_dir) / preset;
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
