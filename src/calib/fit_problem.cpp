// The Ceres problem pieces of the fits (fit_problem.hpp).
#include "fit_problem.hpp"

#include <ceres/line_manifold.h>

#include "pantilt/core/error.hpp"

namespace pantilt::calib::detail {
namespace {

ceres::Problem::Options problem_options() {
  ceres::Problem::Options options;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return options;
}

}  // namespace

FitProblem::FitProblem(double loss_scale)
    : robust_(loss_scale > 0), loss_(loss_scale > 0 ? loss_scale : 1.0), problem_(problem_options()) {}

SolveSettings SolveSettings::corner_fit(const Options& options) {
  SolveSettings settings;
  settings.linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  settings.tolerance = 1e-10;
  settings.max_iterations = options.max_iterations;
  settings.cancelled = options.cancelled;
  return settings;
}

SolveSettings SolveSettings::per_sweep(const Options& options) {
  SolveSettings settings;
  settings.linear_solver = ceres::DENSE_QR;
  settings.tolerance = 1e-14;
  settings.max_iterations = options.max_iterations;
  settings.must_converge = false;
  settings.cancelled = options.cancelled;
  return settings;
}

SolveOutcome solve(ceres::Problem& problem, const SolveSettings& settings, const std::string& what) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = settings.linear_solver;
  if (settings.linear_solver == ceres::SPARSE_NORMAL_CHOLESKY) {
    solver.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  }
  solver.max_num_iterations = settings.max_iterations;
  solver.function_tolerance = settings.tolerance;
  solver.gradient_tolerance = settings.tolerance;
  solver.parameter_tolerance = settings.tolerance;
  solver.num_threads = 1;
  // Options::cancelled, asked once an iteration.
  struct Cancellation : ceres::IterationCallback {
    explicit Cancellation(const std::function<bool()>& asked) : cancelled(asked) {}
    ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
      stopped = stopped || cancelled();
      return stopped ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
    }
    const std::function<bool()>& cancelled;
    bool stopped = false;
  } cancellation(settings.cancelled);
  if (settings.cancelled) solver.callbacks.push_back(&cancellation);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (cancellation.stopped) throw Cancelled("the " + what + " was cancelled");
  const bool stopped = summary.termination_type == ceres::NO_CONVERGENCE && !settings.must_converge;
  if (summary.termination_type != ceres::CONVERGENCE && !stopped) {
    throw Error("the " + what + " did not converge after " + std::to_string(summary.iterations.size()) +
                " iterations: " + summary.message);
  }
  return {int(summary.iterations.size()), summary.termination_type == ceres::CONVERGENCE};
}

void add_line(ceres::Problem& problem, double* line, const Line& start) {
  Eigen::Vector3d::Map(line) = start.point;
  Eigen::Vector3d::Map(line + 3) = start.direction.normalized();
  problem.AddParameterBlock(line, 6, new ceres::LineManifold<3>);
}

void start_joint(const Input& input, int rest, Line start, ceres::Problem& problem, JointFit& joint) {
  const std::vector<double> sweep_angles = orient_sweep(input, joint.view, rest, start);
  joint.moves = moves_of(input, joint.view, rest);
  for (Move& m : joint.moves.moves) m.angle_rad = m.fixed ? 0.0 : joint.view.nominal->angle_rad(m.pulse_us);
  const std::vector<int>& sweep = *joint.view.sweep;
  for (std::size_t i = 0; i < sweep.size(); ++i) {
    Move& m = joint.moves.moves[std::size_t(joint.moves.of_frame[std::size_t(sweep[i])])];
    if (!m.fixed) m.angle_rad = sweep_angles[i];
  }
  add_line(problem, joint.line, start);
}

void add_station_corners(const Input& input, std::array<JointFit, 2>& joints, WorldCorners& world) {
  const PanTiltModel start = model_from(input, joints[0].solved_line(), joints[1].solved_line(), input.rig.pan_servo,
                                        input.rig.tilt_servo);
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    const Frame& f = input.frames[k];
    if (f.station == 0) continue;
    const Eigen::Isometry3d world_T_camera = start.world_T_camera(joints[0].angle_of_frame(k), joints[1].angle_of_frame(k));
    for (const CornerMeasurement& c : f.corners) world.emplace(std::array<int, 3>{f.station, c.row, c.col}, world_T_camera * c.camera_m);
  }
}

void hold_rest_angles(ceres::Problem& problem, std::array<JointFit, 2>& joints) {
  for (JointFit& joint : joints) {
    for (Move& m : joint.moves.moves) {
      if (m.fixed && problem.HasParameterBlock(&m.angle_rad)) problem.SetParameterBlockConstant(&m.angle_rad);
    }
  }
}

std::vector<double*> free_angles_of(std::array<JointFit, 2>& joints, std::array<Eigen::Index, 2>& first_angle) {
  std::vector<double*> free_angles;
  for (std::size_t j = 0; j < 2; ++j) {
    first_angle[j] = Eigen::Index(free_angles.size());
    for (Move& m : joints[j].moves.moves) {
      if (!m.fixed) free_angles.push_back(&m.angle_rad);
    }
  }
  return free_angles;
}

std::array<Line, 2> oriented_lines(std::array<JointFit, 2>& joints) {
  std::array<Line, 2> lines;
  for (std::size_t j = 0; j < 2; ++j) {
    lines[j] = joints[j].solved_line();
    orient_moves(lines[j], joints[j].moves, joints[j].rest_us());
  }
  return lines;
}

std::vector<JointAngles> frame_angles(const Input& input, std::array<JointFit, 2>& joints) {
  std::vector<JointAngles> angles;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    angles.push_back({joints[0].angle_of_frame(k), joints[1].angle_of_frame(k)});
  }
  return angles;
}

}  // namespace pantilt::calib::detail
