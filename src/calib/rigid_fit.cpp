// The rigid fit and its refinement (rigid_fit.hpp), as named steps: the unknowns' start, the
// corners' residuals (and the refinement's servo maps), the gauge, the solution, its
// covariance with the angles eliminated, the summary at the solution, the learned noise's
// residual rows, and the servo maps.
#include "rigid_fit.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "pantilt/core/detail/robust.hpp"
#include "cost_functions.hpp"
#include "covariance.hpp"
#include "fit_problem.hpp"
#include "fit_statistics.hpp"
#include "servo_map_fit.hpp"
#include "whitening.hpp"

namespace pantilt::calib::detail {
namespace {

/// A rest-frame corner this many robust sigmas off the board's grid fitted to the others starts
/// on the grid: it is a gross outlier (a depth that missed the board), and the robust loss would
/// leave a corner started a metre off where it started, its other frames' views all outliers.
constexpr double kGrossStartSigmas = 10.0;

/// The rest frame's corners as the fit's start (rest_corners), but those far off the board's
/// grid (its known geometry, placed on the rest frame's corners by Umeyama) start on the grid.
WorldCorners start_corners(const Input& input, int rest) {
  WorldCorners world = rest_corners(input, rest);
  const Checkerboard& board = input.rig.board;
  Eigen::Matrix3Xd model(3, Eigen::Index(world.size()));
  Eigen::Matrix3Xd measured(3, Eigen::Index(world.size()));
  Eigen::Index i = 0;
  for (const auto& [key, x] : world) {
    model.col(i) = board.corner_m(key[1], key[2]);
    measured.col(i++) = x;
  }
  const Eigen::Isometry3d rest_T_board(Eigen::umeyama(model, measured, false));
  std::vector<double> misses;
  for (Eigen::Index c = 0; c < model.cols(); ++c) misses.push_back((rest_T_board * model.col(c) - measured.col(c)).norm());
  std::vector<double> sorted = misses;
  const double scale = pantilt::detail::median(sorted) / pantilt::detail::kMedianNorm3;
  i = 0;
  for (auto& [key, x] : world) {
    if (misses[std::size_t(i)] > kGrossStartSigmas * scale) x = rest_T_board * model.col(i);
    ++i;
  }
  return world;
}

/// The unknowns' starts: both lines and the moves' angles (start_joint), the corners where the
/// rest frame saw them and each other station's where its frames did, or an earlier fit's.
/// The refinement's maps tie every station's angles; the rigid fit holds a gauge per station.
WorldCorners start_unknowns(const Input& input, const SweepSplit& sweeps, const RigidStart& start, ceres::Problem& problem,
                            std::array<JointFit, 2>& joints) {
  for (std::size_t j = 0; j < 2; ++j) start_joint(input, sweeps.rest, start.lines[j], problem, joints[j]);
  WorldCorners world = start_corners(input, sweeps.rest);
  add_station_corners(input, joints, world);
  if (const RigidFit* warm = start.warm) {
    const std::array<const RotationAxis*, 2> axes{&warm->result.model.pan_axis, &warm->result.model.tilt_axis};
    for (std::size_t j = 0; j < 2; ++j) {
      Eigen::Vector3d::Map(joints[j].line) = axes[j]->point();
      Eigen::Vector3d::Map(joints[j].line + 3) = axes[j]->direction();
      for (std::size_t i = 0; i < joints[j].moves.moves.size(); ++i) {
        joints[j].moves.moves[i].angle_rad = warm->moves[j].moves[i].angle_rad;
      }
    }
    world = warm->world;
  }
  if (!start.refine) hold_station_gauges(input, joints[0].moves);
  return world;
}

/// Every corner of every frame through the full model, whitened by its noise; each residual
/// row's frame into `row_frame`. Returns whether the corners carry their own covariances (PnP:
/// their errors are correlated within a frame).
bool add_corner_residuals(const Input& input, WorldCorners& world, FitProblem& fit, std::array<JointFit, 2>& joints,
                          std::vector<int>& row_frame) {
  bool frame_correlated = false;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    for (const CornerMeasurement& c : input.frames[k].corners) {
      const auto found = world.find({input.frames[k].station, c.row, c.col});
      if (found == world.end()) continue;
      row_frame.insert(row_frame.end(), 3, int(k));
      frame_correlated = frame_correlated || !c.covariance_m2.isZero();
      fit.problem().AddResidualBlock(RigidCornerResidual::Create(c.camera_m, whitening(input.noise, c)), fit.loss(),
                                     joints[0].line, joints[1].line, &joints[0].angle_of_frame(k),
                                     &joints[1].angle_of_frame(k), found->second.data());
    }
  }
  return frame_correlated;
}

/// Ties each free move's angle to the joint's map (ServoMapResidual), but the moves the rigid
/// fit left out of it; returns the map's blocks that are estimated (the gain, the backlash
/// when it is, the curve's).
std::vector<double*> add_servo_map(ceres::Problem& problem, const ServoPrior& prior, JointFit& joint,
                                   std::vector<int>& row_frame) {
  joint.servo[0] = prior.gain;
  joint.servo[1] = prior.backlash_us;
  joint.curve = prior.curve.coefficients_rad;
  for (const std::size_t i : prior.off_map) leave_off_map(joint.moves, i);
  const int terms = int(joint.curve.size());
  for (Move& m : joint.moves.moves) {
    if (m.fixed || m.off_map) continue;
    std::vector<double*> blocks{&m.angle_rad, &joint.servo[0], &joint.servo[1]};
    if (terms > 0) blocks.push_back(joint.curve.data());
    problem.AddResidualBlock(ServoMapResidual::Create(m.pulse_us - joint.rest_us(), m.approach, prior.sigma_rad,
                                                      prior.curve.scale_us, terms),
                             nullptr, blocks);
    row_frame.push_back(-1);
  }
  std::vector<double*> estimated{&joint.servo[0]};
  if (prior.backlash) {
    estimated.push_back(&joint.servo[1]);
  } else {
    problem.SetParameterBlockConstant(&joint.servo[1]);
  }
  if (terms > 0) estimated.push_back(joint.curve.data());
  return estimated;
}

/// A learned noise model's residual rows: each corner's, in the order its block was added
/// (before any servo's), with its whitened rows' leverages.
std::vector<ComponentRow> noise_rows(const Input& input, const WorldCorners& world, const std::vector<JointAngles>& angles,
                                     const PanTiltModel& model, const FitCovariance& covariance) {
  std::vector<ComponentRow> rows;
  const Eigen::VectorXd leverages = covariance.row_leverages();
  Eigen::Index row = 0;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    for (const CornerMeasurement& c : input.frames[k].corners) {
      const auto found = world.find({input.frames[k].station, c.row, c.col});
      if (found == world.end()) continue;
      const Eigen::Vector3d error = c.camera_m - model.camera_from_world(found->second, angles[k].pan_rad, angles[k].tilt_rad);
      add_corner_rows(c.camera_m, error, input.noise.fx_px, leverages.data() + row, rows);
      row += 3;
    }
  }
  return rows;
}

/// The servo maps: fitted to the recovered angles (rigid), or as the refinement solved them;
/// either way what a refinement would start from.
void servo_maps(const Input& input, const RigidStart& start, const FitCovariance& covariance,
                const std::array<Eigen::Index, 2>& first_angle, double factor, const Options& options,
                std::array<JointFit, 2>& joints, RigidFit& fit) {
  Result& result = fit.result;
  const AngleCovariance angles = covariance.angle_covariance();
  for (std::size_t j = 0; j < 2; ++j) {
    JointFit& joint = joints[j];
    const ServoFit servo = fit_joint_map(input, joint.view, joint.moves, j, angles, first_angle[j], factor, options,
                                         !start.refine, result);
    fit.servo_priors[j] = {servo.gain,  servo.backlash_us, servo.both_ways, servo.curve, std::sqrt(servo.servo_variance),
                           {},          servo.sweep_bends};
    for (std::size_t i = 0; i < joint.moves.moves.size(); ++i) {
      if (joint.moves.moves[i].off_map) fit.servo_priors[j].off_map.push_back(i);
    }
    if (start.refine) {
      const ServoPrior& prior = (*start.refine)[j];
      ServoMap& map = j == 0 ? result.model.pan_servo : result.model.tilt_servo;
      JointUncertainty& uncertainty = j == 0 ? result.pan : result.tilt;
      const double gain = joint.servo[0];
      ServoCurve curve = prior.curve;
      curve.coefficients_rad = joint.curve;
      map = servo_map(input, joint.view, gain, prior.backlash ? joint.servo[1] : 0.0, curve);
      uncertainty.gain_pct = 100 * std::sqrt(covariance.kept_block(&joint.servo[0])(0, 0) * factor) / gain;
      uncertainty.settle_deg = rad_to_deg(prior.sigma_rad);
      sweep_bend_uncertainty(prior.sweep_bends, uncertainty);
      if (!curve.empty()) {
        const Eigen::MatrixXd curve_covariance = covariance.kept_block(joint.curve.data()) * factor;
        map = with_fitted_beyond_slopes(map, curve_covariance);
        bend_uncertainty(map, curve_covariance, uncertainty);
      }
    }
    fit.moves[j] = joint.moves;
  }
  name_rest_pulse(result);
}

}  // namespace

RigidFit calibrate_rigid(const Input& input, const SweepSplit& sweeps, const Options& options, const RigidStart& start) {
  FitProblem fit_problem(options.robust_scale_sigma);
  ceres::Problem& problem = fit_problem.problem();

  // 1. The unknowns' starts.
  const std::array<JointView, 2> views = joint_views(input, sweeps);
  std::array<JointFit, 2> joints{JointFit{views[0], {}}, JointFit{views[1], {}}};
  WorldCorners world = start_unknowns(input, sweeps, start, problem, joints);

  // 2. The residuals: every corner of every frame through the full model; the refinement's
  // servo maps.
  std::vector<int> row_frame;  // each residual row's frame (-1: not a corner's)
  const bool frame_correlated = add_corner_residuals(input, world, fit_problem, joints, row_frame);
  std::vector<double*> servo_blocks;
  if (start.refine) {
    for (std::size_t j = 0; j < 2; ++j) {
      const std::vector<double*> blocks = add_servo_map(problem, (*start.refine)[j], joints[j], row_frame);
      servo_blocks.insert(servo_blocks.end(), blocks.begin(), blocks.end());
    }
  }
  hold_rest_angles(problem, joints);

  // 3. The solution.
  SolveSettings settings = SolveSettings::corner_fit(options);
  settings.must_converge = !start.only_a_start;
  const SolveOutcome outcome = solve(problem, settings, "rigid fit");
  const int iterations = outcome.iterations;

  // 4. Uncertainty from the Jacobian at the solution (covariance.hpp), scaled by the reduced
  // chi-square of the whitened residuals, so that a noise model that is right up to a factor
  // still gives honest sigmas.
  std::array<Eigen::Index, 2> first_angle{0, 0};
  const std::vector<double*> free_angles = free_angles_of(joints, first_angle);
  std::vector<double*> kept{joints[0].line, joints[1].line};
  for (auto& [key, corner] : world) kept.push_back(corner.data());
  kept.insert(kept.end(), servo_blocks.begin(), servo_blocks.end());
  const FitCovariance covariance(problem, free_angles, kept);

  // 5. The model and its residuals at the solution; the servo maps come last (they need the
  // reduced chi-square), and the residuals do not use them.
  const std::array<Line, 2> lines = oriented_lines(joints);
  RigidFit fit;
  Result& result = fit.result;
  result.method = start.refine ? Method::refined : Method::rigid;
  result.iterations = iterations;
  fit.converged = outcome.converged;
  result.model = model_from(input, lines[0], lines[1], input.rig.pan_servo, input.rig.tilt_servo);
  const std::vector<JointAngles> angles = frame_angles(input, joints);
  int servo_parameters = 0;
  for (double* block : servo_blocks) servo_parameters += problem.ParameterBlockSize(block);
  FitTally tally;
  tally.parameters = 8 + 3 * int(world.size()) + int(free_angles.size()) + servo_parameters;
  tally.measured = Measured::corners_3d;
  const double factor = summarise_fit(input, angles, result.model, world, options, CornerMetric3d(input.noise), tally, result);
  line_uncertainty(covariance, joints[0].line, factor, frame_correlated, row_frame, result.pan);
  line_uncertainty(covariance, joints[1].line, factor, frame_correlated, row_frame, result.tilt);
  result.noise = input.noise.kind;
  if (input.noise.kind == NoiseModel::Kind::learned && !frame_correlated) {
    fit.component_rows = noise_rows(input, world, angles, result.model, covariance);
  }

  // 6. The servo maps.
  servo_maps(input, start, covariance, first_angle, factor, options, joints, fit);
  fit.world = world;
  return fit;
}

}  // namespace pantilt::calib::detail
