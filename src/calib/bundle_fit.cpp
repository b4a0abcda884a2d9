// The bundle fit (bundle_fit.hpp), as named steps: the pixels checked, the start from the rigid
// fit (each station's board pose from its corners), every corner's pixel and depth, the gauge
// and the camera's freedom, the solution (the rigid fit's result when the camera is held and
// does not fit), its covariance, the model and its residuals, the servo maps and the camera's
// sigmas.
#include "bundle_fit.hpp"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "covariance.hpp"
#include "fit_problem.hpp"
#include "fit_statistics.hpp"
#include "held_quantities.hpp"
#include "pantilt/core/error.hpp"
#include "pixel_residual.hpp"
#include "servo_map_fit.hpp"
#include "whitening.hpp"

namespace pantilt::calib::detail {
namespace {

void require_pixels(const Input& input) {
  for (const Frame& f : input.frames) {
    for (const CornerMeasurement& c : f.corners) {
      if (!c.pixel.allFinite()) {
        throw InputError("frame " + std::to_string(f.frame) + ": corner (" + std::to_string(c.row) + ", " +
                         std::to_string(c.col) +
                         ") has no pixel; the bundle method fits the corners' pixels, which datasets with images "
                         "give (corners.csv holds 3D corners only: use rigid or refined)");
      }
    }
  }
}

/// The rigid motion taking the board's corners (row, col) onto their measured positions
/// (Umeyama, no scale), as angle-axis and translation.
std::array<double, 6> board_pose(const Checkerboard& board, const std::vector<std::pair<Eigen::Vector2i, Eigen::Vector3d>>& corners) {
  Eigen::Matrix3Xd model(3, Eigen::Index(corners.size()));
  Eigen::Matrix3Xd measured(3, Eigen::Index(corners.size()));
  for (std::size_t i = 0; i < corners.size(); ++i) {
    model.col(Eigen::Index(i)) = board.corner_m(corners[i].first[0], corners[i].first[1]);
    measured.col(Eigen::Index(i)) = corners[i].second;
  }
  const Eigen::Matrix4d world_T_board = Eigen::umeyama(model, measured, false);
  const Eigen::AngleAxisd rotation(Eigen::Matrix3d(world_T_board.topLeftCorner<3, 3>()));
  const Eigen::Vector3d w = rotation.angle() * rotation.axis();
  return {w.x(), w.y(), w.z(), world_T_board(0, 3), world_T_board(1, 3), world_T_board(2, 3)};
}

/// Each station's board pose in the world from its corners' world positions (the rigid
/// fit's), and station 0's from the rest frame's measured corners, which define the world.
std::map<int, std::array<double, 6>> board_poses(const Input& input, const WorldCorners& world, int rest) {
  std::map<int, std::vector<std::pair<Eigen::Vector2i, Eigen::Vector3d>>> corners;  // (row, col), world
  for (const auto& [key, x] : world) corners[key[0]].emplace_back(Eigen::Vector2i(key[1], key[2]), x);
  corners[0].clear();
  for (const CornerMeasurement& c : input.frames[std::size_t(rest)].corners) {
    corners[0].emplace_back(Eigen::Vector2i(c.row, c.col), c.camera_m);
  }
  std::map<int, std::array<double, 6>> poses;
  for (const auto& [station, seen] : corners) poses[station] = board_pose(input.rig.board, seen);
  return poses;
}

/// Every board corner in the world, from each station's solved pose.
/// A board pose (angle-axis, translation) as the isometry it stands for.
Eigen::Isometry3d board_isometry(const std::array<double, 6>& board) {
  const Eigen::Vector3d w(board[0], board[1], board[2]);
  Eigen::Isometry3d world_T_board = Eigen::Isometry3d::Identity();
  world_T_board.translation() = Eigen::Vector3d(board[3], board[4], board[5]);
  if (w.norm() > 0.0) world_T_board.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  return world_T_board;
}

WorldCorners board_corners(const Input& input, const std::map<int, std::array<double, 6>>& boards) {
  WorldCorners world;
  for (const auto& [station, board] : boards) {
    const Eigen::Isometry3d world_T_board = board_isometry(board);
    for (int row = 0; row < input.rig.board.rows; ++row) {
      for (int col = 0; col < input.rig.board.cols; ++col) {
        world[{station, row, col}] = world_T_board * input.rig.board.corner_m(row, col);
      }
    }
  }
  return world;
}

/// The unknowns as the fit works on them.
struct BundleUnknowns {
  std::array<JointFit, 2> joints;
  std::map<int, std::array<double, 6>> boards;
  std::array<double, 9> camera{};
  /// The board's scale against its given squares: held at 1, a parameter only to be tested.
  double board_scale = 1.0;
};

/// The start: the rigid fit's lines and angles, the board where the rest frame saw it (another
/// station's where the rigid fit put its corners), the given camera; or a warm fit's.
void start_unknowns(const Input& input, const SweepSplit& sweeps, const RigidFit& rigid, const BundleFit* warm,
                    ceres::Problem& problem, BundleUnknowns& x) {
  const std::array<const RotationAxis*, 2> axes{&rigid.result.model.pan_axis, &rigid.result.model.tilt_axis};
  for (std::size_t j = 0; j < 2; ++j) add_line(problem, x.joints[j].line, {axes[j]->direction(), axes[j]->point()});
  x.boards = board_poses(input, rigid.world, sweeps.rest);
  const PinholeCamera& given = input.rig.camera;
  x.camera = {given.fx, given.fy, given.cx, given.cy, given.distortion[0], given.distortion[1],
              given.distortion[2], given.distortion[3], given.distortion[4]};
  if (warm == nullptr) return;
  for (std::size_t j = 0; j < 2; ++j) {
    x.joints[j].moves = warm->moves[j];
    std::copy(warm->lines[j].begin(), warm->lines[j].end(), x.joints[j].line);
  }
  x.boards = warm->boards;
  x.camera = warm->camera;
  x.board_scale = warm->board_scale;
}

/// Every corner's pixel, whitened by its own covariance (or the detector's noise), and its
/// depth where measured. Returns the pixels' and the depths' counts; `row_frame`: each residual
/// row's frame, in the problem's order.
std::pair<int, int> add_residuals(const Input& input, const NoiseModel& noise, FitProblem& fit, BundleUnknowns& x,
                                  std::vector<int>& row_frame) {
  int pixels = 0;
  int depths = 0;
  std::array<JointFit, 2>& joints = x.joints;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    double* board = x.boards.at(input.frames[k].station).data();
    for (const CornerMeasurement& c : input.frames[k].corners) {
      const Eigen::Vector3d corner_board_m = input.rig.board.corner_m(c.row, c.col);
      fit.problem().AddResidualBlock(PixelResidual::Create(c.pixel, corner_board_m, pixel_whitening(c, noise)), fit.loss(),
                                     joints[0].line, joints[1].line, &joints[0].angle_of_frame(k),
                                     &joints[1].angle_of_frame(k), board, x.camera.data(), &x.board_scale);
      row_frame.insert(row_frame.end(), 2, int(k));
      ++pixels;
      if (std::isfinite(c.depth_m)) {
        fit.problem().AddResidualBlock(DepthResidual::Create(c.depth_m, corner_board_m, noise.depth_sigma_m(c.depth_m)),
                                       fit.loss(), joints[0].line, joints[1].line, &joints[0].angle_of_frame(k),
                                       &joints[1].angle_of_frame(k), board, &x.board_scale);
        row_frame.push_back(int(k));
        ++depths;
      }
    }
  }
  return {pixels, depths};
}

/// The camera's parameters the fit frees: none (Intrinsics::fixed), all but k3 or all
/// (refined), and those `freed` adds; their count.
int free_camera(const Options& options, const Freed& freed, ceres::Problem& problem, double* camera) {
  std::vector<int> held;
  for (const HeldQuantity quantity : held_quantities(options)) {
    for (const int i : camera_parameters(quantity)) {
      if (!freed.camera[std::size_t(i)]) held.push_back(i);
    }
  }
  std::sort(held.begin(), held.end());
  if (held.size() == 9) {
    problem.SetParameterBlockConstant(camera);
    return 0;
  }
  if (!held.empty()) problem.SetManifold(camera, new ceres::SubsetManifold(9, held));
  return 9 - int(held.size());
}

/// The pixels' squared misses at the solution (their sum, px^2), and a learned model's rows in
/// the order their blocks were added: the pixel's two (their variance lateral_px^2 once whitened
/// by their covariance's shape), the depth's (depth_m^2 + z^4 depth_per_m2^2).
double pixel_tally(const Input& input, const NoiseModel& noise, const Result& result, const WorldCorners& world,
                   const std::vector<JointAngles>& angles, const Eigen::VectorXd& leverages, bool learning,
                   std::vector<ComponentRow>& rows) {
  double squares_px = 0.0;
  Eigen::Index row = 0;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    for (const CornerMeasurement& c : input.frames[k].corners) {
      const Eigen::Vector3d seen = result.model.camera_from_world(world.at({input.frames[k].station, c.row, c.col}),
                                                                  angles[k].pan_rad, angles[k].tilt_rad);
      const Eigen::Vector2d miss_px = result.model.camera.project(seen) - c.pixel;
      squares_px += miss_px.squaredNorm();
      if (!learning) continue;
      const Eigen::Vector2d whitened = pixel_whitening(c, noise) * miss_px;
      for (int axis = 0; axis < 2; ++axis) {
        const double squared_px2 = std::pow(whitened[axis] * noise.learned.lateral_px, 2);
        rows.push_back({{1.0, 0.0, 0.0, 0.0}, squared_px2, leverages[row++]});
      }
      if (!std::isfinite(c.depth_m)) continue;
      const double miss_m = seen.z() - c.depth_m;
      rows.push_back({{0.0, 0.0, 1.0, std::pow(c.depth_m, 4)}, miss_m * miss_m, leverages[row++]});
    }
  }
  return squares_px;
}

}  // namespace

BundleFit calibrate_bundle(const Input& input, const SweepSplit& sweeps, const Options& options, const RigidFit& rigid,
                           const NoiseModel& noise, const BundleFit* warm, const Freed& freed) {
  require_pixels(input);
  FitProblem fit_problem(options.robust_scale_sigma);
  ceres::Problem& problem = fit_problem.problem();

  // 1. The starts.
  const std::array<JointView, 2> views = joint_views(input, sweeps);
  BundleUnknowns x{{JointFit{views[0], rigid.moves[0]}, JointFit{views[1], rigid.moves[1]}}, {}, {}};
  start_unknowns(input, sweeps, rigid, warm, problem, x);
  std::array<JointFit, 2>& joints = x.joints;

  // 2. The residuals. Gauge: the rest frame's angles are zero by definition. The board's known
  // squares fix the scale, so the camera can be refined with the rest.
  std::vector<int> row_frame;
  const auto [pixels, depths] = add_residuals(input, noise, fit_problem, x, row_frame);
  hold_rest_angles(problem, joints);
  if (!freed.board_scale) problem.SetParameterBlockConstant(&x.board_scale);
  const int camera_dof = free_camera(options, freed, problem, x.camera.data());

  // 3. The solution, and its covariance with the angles eliminated. Intrinsics that do not fit
  // the images keep a fit with the camera held crawling (a 5 % wrong fx: 100 iterations for 5 %
  // of the cost): it is taken where it stopped, told so, and its misfit is looked into
  // (culprit.hpp). Should it fail outright, the rigid fit it started from is the result.
  SolveSettings settings = SolveSettings::corner_fit(options);
  settings.must_converge = camera_dof > 0;
  SolveOutcome outcome;
  try {
    outcome = solve(problem, settings, "bundle fit");
  } catch (const Error& e) {
    if (camera_dof > 0) throw;
    // Without a converged rigid fit there is no result to fall back to.
    if (!rigid.converged) {
      throw Error(std::string(e.what()) + "; nor did the rigid fit it started from, with the camera as given: check the "
                  "camera's intrinsics (fx, fy, cx, cy, the distortion) and the board's squares");
    }
    BundleFit fit;
    fit.fell_back = true;
    fit.result = rigid.result;
    Diagnostic d;
    d.code = Diagnostic::Code::held_camera_did_not_converge;
    d.detail = e.what();
    add_diagnostic(fit.result, d);
    return fit;
  }
  const int iterations = outcome.iterations;
  std::array<Eigen::Index, 2> first_angle{0, 0};
  const std::vector<double*> free_angles = free_angles_of(joints, first_angle);
  std::vector<double*> kept{joints[0].line, joints[1].line};
  for (auto& [station, board] : x.boards) kept.push_back(board.data());
  if (camera_dof > 0) kept.push_back(x.camera.data());
  if (freed.board_scale) kept.push_back(&x.board_scale);
  const FitCovariance covariance(problem, free_angles, kept);

  // 4. The model, its pixel and 3D residuals.
  const std::array<Line, 2> lines = oriented_lines(joints);
  BundleFit fit;
  Result& result = fit.result;
  result.method = Method::bundle;
  result.noise = noise.kind;
  result.iterations = rigid.result.iterations + iterations;
  result.model = model_from(input, lines[0], lines[1], input.rig.pan_servo, input.rig.tilt_servo);
  if (!outcome.converged) {
    Diagnostic d;
    d.code = Diagnostic::Code::held_camera_did_not_converge;
    d.count = iterations;
    add_diagnostic(result, d);
  }
  PinholeCamera& solved = result.model.camera;
  solved.fx = x.camera[0];
  solved.fy = x.camera[1];
  solved.cx = x.camera[2];
  solved.cy = x.camera[3];
  std::copy(x.camera.begin() + 4, x.camera.end(), solved.distortion.begin());
  const WorldCorners world = board_corners(input, x.boards);
  const bool learning = noise.kind == NoiseModel::Kind::learned && options.learn_noise;
  const Eigen::VectorXd leverages = learning ? covariance.row_leverages() : Eigen::VectorXd();
  const std::vector<JointAngles> angles = frame_angles(input, joints);
  const double squares_px = pixel_tally(input, noise, result, world, angles, leverages, learning, fit.component_rows);
  FitTally tally;
  tally.parameters = 8 + 6 * int(x.boards.size()) + camera_dof + int(freed.board_scale) + int(free_angles.size());
  tally.measured = depths > 0 ? Measured::pixels_and_depths : Measured::pixels;
  tally.camera_held = camera_dof == 0;
  const double factor =
      summarise_fit(input, angles, result.model, world, options, CornerMetricPixels(noise, result.model.camera), tally, result);
  result.rms_residual_px = std::sqrt(squares_px / pixels);
  line_uncertainty(covariance, joints[0].line, factor, false, {}, result.pan);
  line_uncertainty(covariance, joints[1].line, factor, false, {}, result.tilt);
  // The held quantities' tests, of a fit that frees none (a culprit search's refits are asked
  // their cost only). Trimming can leave a frame without rows (every corner far off the model:
  // a misfit its own diagnostics tell), whose angle the test then cannot eliminate: no tests.
  if (!freed.any()) {
    try {
      result.held_tests = test_held_quantities(problem, FitCovariance(problem, free_angles, kept, FitCovariance::Rows::trimmed),
                                               held_quantities(options), {x.camera.data(), &x.board_scale, input.rig.board.square_m},
                                               factor, row_frame);
    } catch (const Error&) {
      result.held_tests.clear();
    }
  }
  fit.cost = Eigen::Map<const Eigen::VectorXd>(covariance.residuals().data(), Eigen::Index(covariance.residuals().size())).squaredNorm();

  // 5. The servo maps from the angles, as the rigid fit's; the camera's sigmas.
  const AngleCovariance angle_covariance = covariance.angle_covariance();
  for (std::size_t j = 0; j < 2; ++j) {
    fit_joint_map(input, joints[j].view, joints[j].moves, j, angle_covariance, first_angle[j], factor, options, true,
                  result);
  }
  name_rest_pulse(result);
  if (camera_dof > 0) {
    const Eigen::Matrix<double, 9, 9> camera_covariance = covariance.kept_block(x.camera.data()) * factor;
    const Eigen::VectorXd sigma = camera_covariance.diagonal().cwiseSqrt();
    CameraUncertainty camera;
    camera.fx_px = sigma[0];
    camera.fy_px = sigma[1];
    camera.cx_px = sigma[2];
    camera.cy_px = sigma[3];
    camera.distortion = {sigma[4], sigma[5], sigma[6], sigma[7], sigma[8]};
    camera.covariance = camera_covariance;
    result.camera = camera;
    result.camera->projection = projection_uncertainty(result.model.camera, camera_covariance);
    for (std::size_t i = 0; i < 9; ++i) fit.camera_sigma[i] = sigma[Eigen::Index(i)];
  }
  if (freed.board_scale) fit.board_scale_sigma = std::sqrt(covariance.kept_block(&x.board_scale)(0, 0) * factor);
  for (std::size_t j = 0; j < 2; ++j) {
    fit.moves[j] = joints[j].moves;
    std::copy(joints[j].line, joints[j].line + 6, fit.lines[j].begin());
  }
  result.world_T_board = board_isometry(x.boards.at(0));
  fit.boards = x.boards;
  fit.camera = x.camera;
  fit.board_scale = x.board_scale;
  return fit;
}

}  // namespace pantilt::calib::detail
