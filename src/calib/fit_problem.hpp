// The Ceres problem pieces of the fits (not installed): a problem with its robust loss, the
// lines on their manifold, each joint's unknowns (its line, an angle per servo move, the
// refinement's map) and their start, the gauges, and one solve() whose settings each fit
// states.
#pragma once

#include <ceres/ceres.h>

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "internal.hpp"
#include "moves.hpp"
#include "pantilt/calib/calibrate.hpp"

namespace pantilt::calib::detail {

/// A fit's problem, with one Cauchy loss of scale `loss_scale` (in the residuals' units; 0: none)
/// for every residual that takes it, owned here: Ceres would otherwise own one per block.
class FitProblem {
 public:
  explicit FitProblem(double loss_scale);
  ceres::Problem& problem() { return problem_; }
  /// The robust loss, nullptr when switched off (robust_scale_sigma 0): plain least squares.
  ceres::LossFunction* loss() { return robust_ ? &loss_ : nullptr; }

 private:
  bool robust_;
  ceres::CauchyLoss loss_;
  ceres::Problem problem_;
};

/// How a fit is solved and when its end is a failure.
struct SolveSettings {
  ceres::LinearSolverType linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  /// Relative changes (function, gradient, parameters) at which the solve stops.
  double tolerance = 1e-10;
  int max_iterations = 100;
  /// False: stopping at max_iterations is accepted (a start that another fit goes on from, or a
  /// fit whose last steps change nothing the user sees); only a failure throws.
  bool must_converge = true;
  /// Options::cancelled: asked at every iteration; true aborts the solve (pantilt::Cancelled).
  std::function<bool()> cancelled;

  /// The corner fits' (rigid, refined, bundle): sparse normal Cholesky (Eigen's), one thread.
  /// J^T J is small (the corners and lines are dense, the angles each touch only them), and on
  /// the paper-sized problem it beat Ceres' Schur solvers, whose per-cell locks cost more than
  /// the arithmetic; the evaluation is cheap with the analytic Jacobian, and a second thread
  /// measured slower. Relative changes of 1e-10 are far below the noise.
  static SolveSettings corner_fit(const Options& options);
  /// The per-sweep geometric fit (joint): a few hundred residuals and a handful of unknowns,
  /// dense QR, to 1e-14; stopping at max_iterations is accepted, as the paper's fit would.
  static SolveSettings per_sweep(const Options& options);
};

/// How a solve ended: the iterations it took, and whether it converged (false: it stopped at
/// max_iterations, which the settings accepted).
struct SolveOutcome {
  int iterations = 0;
  bool converged = true;
};

/// Solves; throws Error naming `what` when it fails (or, when it must, does not converge).
SolveOutcome solve(ceres::Problem& problem, const SolveSettings& settings, const std::string& what);

/// A line's parameter block (origin, unit direction) on ceres::LineManifold<3>.
void add_line(ceres::Problem& problem, double* line, const Line& start);

/// One joint's unknowns in a fit: its line, one angle per servo move, and (the refinement) its
/// map's parameters.
struct JointFit {
  JointView view;
  Moves moves;
  double line[6] = {};
  double servo[2] = {0.0, 0.0};  ///< the refinement's map: gain rad/us, backlash us
  std::vector<double> curve = {};  ///< and its curve's coefficients (rad)

  double& angle_of_frame(std::size_t k) { return moves.moves[std::size_t(moves.of_frame[k])].angle_rad; }
  double rest_us() const { return view.nominal->rest_us(); }
  /// The line as solved, normalised.
  Line solved_line() const {
    return {Eigen::Map<const Eigen::Vector3d>(line + 3).normalized(), Eigen::Map<const Eigen::Vector3d>(line)};
  }
};

/// The start of a joint: the closed-form line, oriented; each move's angle from the frames'
/// measured turn (its sweep's frames) or the nominal map (mixed frames).
void start_joint(const Input& input, int rest, Line start, ceres::Problem& problem, JointFit& joint);

/// The corners of every station but the rest frame's in the world, where its frames saw them
/// (each corner from the first frame that has it) turned back through the joints' start: the
/// start lines and angles.
void add_station_corners(const Input& input, std::array<JointFit, 2>& joints, WorldCorners& world);

/// Gauge: the rest frame is the world, so its angles are zero by definition.
void hold_rest_angles(ceres::Problem& problem, std::array<JointFit, 2>& joints);

/// Every free move angle, pan's then tilt's (the covariance's eliminated blocks), and where
/// each joint's begin.
std::vector<double*> free_angles_of(std::array<JointFit, 2>& joints, std::array<Eigen::Index, 2>& first_angle);

/// Both solved lines, with their moves' angles, in the sign convention.
std::array<Line, 2> oriented_lines(std::array<JointFit, 2>& joints);

/// Each frame's solved angles (pan, tilt).
std::vector<JointAngles> frame_angles(const Input& input, std::array<JointFit, 2>& joints);

}  // namespace pantilt::calib::detail
