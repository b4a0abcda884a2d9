// pt_calibrate on rendered images, as a user with an RGB-D camera (paper preset) or a webcam
// (desk preset; webcam, a wide distorting lens) would run it: images -> corners -> calibration, checked against truth.yaml;
// heavy depth damage at the corners; the report picture; frames without a board skipped with
// a warning; bad images stop with a message naming the file and write nothing. Labelled slow (rendering).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pantilt/core/units.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/io/number_format.hpp"
#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

namespace pantilt {
namespace {

using testing::run_tool;
using testing::ToolRun;
namespace fs = std::filesystem;

struct AxisErrors {
  double direction_deg[2];
  double point_mm[2];
  double sigma_direction_deg[2];
  double sigma_point_mm[2];
};

AxisErrors errors(const io::Calibration& result, const io::Calibration& truth) {
  AxisErrors e{};
  const RotationAxis* estimated[] = {&result.model.pan_axis, &result.model.tilt_axis};
  const RotationAxis* true_axis[] = {&truth.model.pan_axis, &truth.model.tilt_axis};
  const io::JointEstimate* sigma[] = {&*result.pan, &*result.tilt};
  for (int j = 0; j < 2; ++j) {
    e.direction_deg[j] = rad_to_deg(direction_difference_rad(*estimated[j], *true_axis[j]));
    e.point_mm[j] = (estimated[j]->point() - true_axis[j]->point()).norm() * 1e3;
    e.sigma_direction_deg[j] = sigma[j]->sigma_direction_deg;
    e.sigma_point_mm[j] = sigma[j]->sigma_point_mm;
  }
  return e;
}

class PtCalibrateImages : public ::testing::Test {
 protected:
  ToolRun run(const std::string& tool, const std::string& arguments) const {
    return run_tool(tool, arguments, dir_.path());
  }
  /// A rendered dataset (one per preset, seed and options, shared by the tests of a run).
  static fs::path render(const std::string& preset, int seed, const std::string& options = "") {
    static testing::TempDir datasets;
    const fs::path out = datasets.path() / (preset + std::to_string(seed) + (options.empty() ? "" : "-damaged"));
    if (!fs::exists(out)) {
      const ToolRun r = run_tool(PT_SIM_PATH, "--preset " + preset + " --seed " + std::to_string(seed) + " " + options +
                                                  " --out " + out.string(),
                                 datasets.path());
      EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    return out;
  }
  /// Calibrates an RGB-only preset's rendered images (seed 42) with `method` ("" for the
  /// default) and checks the axes against the truth, within `sigmas` of their 1-sigma and the
  /// measured errors with a margin; returns the run for further checks.
  ToolRun calibrates_rgb_only(const std::string& preset, const std::string& method, double sigmas) const {
    const fs::path dataset = render(preset, 42);
    const fs::path calib = dir_.path() / (preset + method + "-calib.yaml");
    const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() +
                                                 (method.empty() ? "" : " --method " + method) + " --out " + calib.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (r.exit_code != 0) return r;
    EXPECT_NE(r.out.find("corners from the images (rgb, PnP)"), std::string::npos) << r.out;
    // Without depth nothing measures the scale: the summary says what it rests on.
    EXPECT_NE(r.out.find("scale: from rig.yaml's board.square_m ("), std::string::npos) << r.out;
    const io::Calibration result = io::read_calibration(calib);
    EXPECT_EQ(result.fit->method, method.empty() ? "bundle" : method);
    const AxisErrors e = errors(result, io::read_calibration(dataset / "truth.yaml"));
    for (int j = 0; j < 2; ++j) {
      SCOPED_TRACE(j == 0 ? "pan" : "tilt");
      EXPECT_LT(e.point_mm[j], sigmas * e.sigma_point_mm[j]);
      EXPECT_LT(e.direction_deg[j], sigmas * e.sigma_direction_deg[j]);
      EXPECT_LT(e.point_mm[j], 1.5);
      EXPECT_LT(e.direction_deg[j], 0.02);
    }
    return r;
  }
  /// A copy of a dataset to damage.
  fs::path copy(const fs::path& dataset) const {
    const fs::path out = dir_.path() / dataset.filename();
    fs::copy(dataset, out, fs::copy_options::recursive);
    return out;
  }
  testing::TempDir dir_;
};

TEST_F(PtCalibrateImages, RgbdImagesOfThePaperRigCalibrateWithinTheirSigmas) {
  const fs::path dataset = render("paper", 41);
  const fs::path calib = dir_.path() / "calib.yaml";
  const fs::path corners = dir_.path() / "corners.csv";
  const fs::path report = dir_.path() / "report";
  const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + calib.string() +
                                               " --save-corners " + corners.string() + " --report-dir " + report.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The report: a picture the size the layout gives, and the printed summary as text.
  const cv::Mat picture = cv::imread((report / "report.png").string());
  ASSERT_FALSE(picture.empty());
  EXPECT_EQ(picture.cols, 1600);
  EXPECT_GE(picture.rows, 800);
  EXPECT_EQ(r.out.rfind(testing::slurp(report / "report.txt"), 0), 0u) << r.out;
  EXPECT_NE(r.out.find("corners from the images (rgbd, depth): board found in 39 of 39 frames, 2730 corners"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("scale: "), std::string::npos) << "the depths measure the scale:\n" << r.out;
  // The pixel fit learned its own noise: the corner model's on these renders (seed 41: 0.0061
  // px, where the images' noise predicts 0.0043 px and cornerSubPix's was 0.022; far below the
  // 0.1 px --pixel-sigma given) and the plane fits' depths (0.04 mm).
  EXPECT_NE(r.out.find("noise: learned from the pixel fit's residuals ("), std::string::npos) << r.out;
  const io::Calibration fitted = io::read_calibration(calib);
  ASSERT_TRUE(fitted.fit && fitted.fit->learned_noise);
  EXPECT_EQ(fitted.fit->noise, "learned");
  EXPECT_GT(fitted.fit->learned_noise->lateral_px, 0.003);
  EXPECT_LT(fitted.fit->learned_noise->lateral_px, 0.015);
  EXPECT_EQ(fitted.fit->learned_noise->lateral_mm, 0.0);
  EXPECT_GT(fitted.fit->learned_noise->depth_mm, 0.01);
  EXPECT_LT(fitted.fit->learned_noise->depth_mm, 0.2);
  const AxisErrors e = errors(fitted, io::read_calibration(dataset / "truth.yaml"));
  for (int j = 0; j < 2; ++j) {
    SCOPED_TRACE(j == 0 ? "pan" : "tilt");
    EXPECT_LT(e.direction_deg[j], 3 * e.sigma_direction_deg[j]);
    EXPECT_LT(e.point_mm[j], 3 * e.sigma_point_mm[j]);
    // Seed 41, the noise learned: the pan point 0.03 mm off, the tilt point 0.31 mm (2.4 of its 0.13 mm
    // sigma); direction sigmas 0.0006 and 0.0020 deg (docs/benchmarks.md, seeds 41-50).
    EXPECT_LT(e.point_mm[j], 1.0);
    EXPECT_LT(e.direction_deg[j], 0.01);
  }
  // The saved corners are a corners.csv the tool reads back.
  const io::Dataset read = io::read_dataset(dataset, {true, false});
  EXPECT_EQ(io::parse_corners(testing::slurp(corners), corners.string(), read.rig, read.frames).size(), 2730u);
}

TEST_F(PtCalibrateImages, HolesAndFlyingPixelsAtTheCornersDoNotMoveTheResultBeyondItsSigma) {
  const fs::path clean = render("paper", 41);
  const fs::path damaged = render("paper", 41, "--holes 40 --dark-dropout 0.5");
  io::Calibration results[2];
  for (int i = 0; i < 2; ++i) {
    const fs::path calib = dir_.path() / ("calib" + std::to_string(i) + ".yaml");
    const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + (i == 0 ? clean : damaged).string() + " --out " + calib.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    if (i == 1) std::cout << r.out;
    results[i] = io::read_calibration(calib);
  }
  const AxisErrors e = errors(results[1], results[0]);  // damaged against clean
  for (int j = 0; j < 2; ++j) {
    SCOPED_TRACE(j == 0 ? "pan" : "tilt");
    EXPECT_LT(e.direction_deg[j], e.sigma_direction_deg[j]);
    EXPECT_LT(e.point_mm[j], e.sigma_point_mm[j]);
  }
}

// The desk webcam's images by default: the bundle fit of their pixels. Over seeds 51-60 its
// errors are 0.2-1.9 of their sigmas (docs/benchmarks.md).
TEST_F(PtCalibrateImages, WebcamImagesOfTheDeskRigCalibrateByTheirPixels) { calibrates_rgb_only("desk", "", 3.0); }

// The same by the 3D corners of PnP poses: those corners share their frame's pose error, so
// the sigmas are the frame-clustered ones, and they run short: over 10 seeds the errors' RMS
// is 1.35x (point) and 1.21x (direction) the reported sigma, the worst of 20 axes 3.5x
// (docs/benchmarks.md). This seed's tilt point is off by 3.04 of its sigma: 4 sigma here.
TEST_F(PtCalibrateImages, WebcamImagesOfTheDeskRigCalibrateByPnp) {
  const ToolRun r = calibrates_rgb_only("desk", "rigid", 4.0);
  // The PnP corners' pixel noise, from the poses' reprojection (seed 42: 0.0075 px; 0.026 from
  // cornerSubPix's corners), their covariances' scale; no depth.
  EXPECT_NE(r.out.find("noise: own covariances (PnP), their pixel noise learned from the poses' reprojection: 0.00"),
            std::string::npos)
      << r.out;
  const io::Calibration result = io::read_calibration(dir_.path() / "deskrigid-calib.yaml");
  ASSERT_TRUE(result.fit && result.fit->learned_noise);
  EXPECT_EQ(result.fit->noise, "own covariances");
  EXPECT_GT(result.fit->learned_noise->sigma_lateral_px, 0.0);
  EXPECT_EQ(result.fit->learned_noise->depth_mm, 0.0);
}

// A wide webcam lens with strong barrel distortion (k1 -0.27), its intrinsics given: the
// bundle fit calibrates the rig within the desk lens's bounds. Its sigmas hold for independent
// detector noise; here the corners' own error on the renders (0.008 px RMS noise-free, about the
// learned pixel noise) is alike on every seed of this one rig and in neighbouring frames, so the
// pan point's error runs 2.1-5.5 of its sigma over seeds 51-60 (0.064 mm RMS; seed 42: 3.1,
// 0.048 mm), the tilt's 0.3-2.7 (docs/benchmarks.md): 5 sigma here.
TEST_F(PtCalibrateImages, AWideDistortingWebcamLensWithItsIntrinsicsCalibratesByItsPixels) {
  const ToolRun r = calibrates_rgb_only("webcam", "", 5.0);
  EXPECT_NE(r.out.find("board found in 40 of 40 frames"), std::string::npos) << r.out;
}

// The bundle method on the wide webcam's images, its camera refined from rig.yaml's true
// intrinsics: every intrinsic within 3 of its sigmas of the truth (seed 42: all within 2.3,
// fx 641.63 +- 0.21 px against 642), the axes within the PnP bounds, and the calibration file
// says the camera was refined.
TEST_F(PtCalibrateImages, TheBundleMethodRefinesAWideLensWithinItsSigmas) {
  const fs::path dataset = render("webcam", 42);
  const fs::path calib = dir_.path() / "bundle.yaml";
  const ToolRun r =
      run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --method bundle --intrinsics refine --out " + calib.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(refined; 1-sigma fx"), std::string::npos) << r.out;
  const io::Calibration result = io::read_calibration(calib);
  const io::Calibration truth = io::read_calibration(dataset / "truth.yaml");
  ASSERT_TRUE(result.camera && result.camera->sigma);
  EXPECT_EQ(result.camera->source, "refined");
  const std::array<double, 9>& sigma = *result.camera->sigma;
  const PinholeCamera& c = result.model.camera;
  const PinholeCamera& t = truth.model.camera;
  const double estimated[] = {c.fx, c.fy, c.cx, c.cy, c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3]};
  const double true_value[] = {t.fx, t.fy, t.cx, t.cy, t.distortion[0], t.distortion[1], t.distortion[2], t.distortion[3]};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_LT(std::abs(estimated[i] - true_value[i]), 3 * sigma[i]) << "intrinsic " << i;
  const AxisErrors e = errors(result, truth);
  for (int j = 0; j < 2; ++j) {
    SCOPED_TRACE(j == 0 ? "pan" : "tilt");
    EXPECT_LT(e.point_mm[j], 3 * e.sigma_point_mm[j]);
    EXPECT_LT(e.direction_deg[j], 3 * e.sigma_direction_deg[j]);
    EXPECT_LT(e.point_mm[j], 1.5);
    EXPECT_LT(e.direction_deg[j], 0.03);
  }
}

// A rig.yaml whose focal length is 5 % off: the 3D-corner fit says the data do not fit and
// points at the camera; the bundle fit with the camera held names the focal length and by how
// much; --strict refuses to write; refining the camera finds the true focal length.
TEST_F(PtCalibrateImages, AWrongFocalLengthIsToldAndTheBundleFitFindsTheRightOne) {
  const fs::path dataset = copy(render("webcam", 42));
  const PinholeCamera truth = io::read_calibration(dataset / "truth.yaml").model.camera;
  std::string rig = testing::slurp(dataset / "rig.yaml");
  const std::string fx = "fx: " + io::shortest_decimal(truth.fx);
  ASSERT_NE(rig.find(fx), std::string::npos) << rig;
  rig.replace(rig.find(fx), fx.size(), "fx: " + io::shortest_decimal(truth.fx * 1.05));
  std::ofstream(dataset / "rig.yaml") << rig;
  const fs::path calib = dir_.path() / "c.yaml";
  ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --method rigid --out " + calib.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The learned noise takes up most of the misfit; the frames whose corners sit far off the
  // model give it away.
  EXPECT_NE(r.err.find("frames have over a quarter of their 3D corners far off the calibrated model"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("--method bundle --intrinsics refine fits the camera too"), std::string::npos) << r.err;
  // By default (bundle, the camera held) the pixels miss by far more than the images' own noise,
  // and freeing the held quantities one at a time names the focal length, by how much.
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + calib.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("times what the images' own noise predicts"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("warning: the focal length looks 5.0 % long"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("try --intrinsics refine"), std::string::npos) << r.err;
  // --strict writes nothing and says why.
  fs::remove(calib);
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --strict --out " + calib.string());
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find("nothing was written (--strict)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(calib));
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --method bundle --intrinsics refine --out " + calib.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const io::Calibration result = io::read_calibration(calib);
  ASSERT_TRUE(result.camera && result.camera->sigma);
  EXPECT_LT(std::abs(result.model.camera.fx - truth.fx), 3 * (*result.camera->sigma)[0]);
}

// A webcam nobody calibrated: rig.yaml gives only the image size. The sweep's corners give the
// intrinsics (calibrateCamera), the bundle fit refines them with the rig: fx, fy, cx, cy within
// 3 of their sigmas of the truth, the file says they were estimated, the summary forecasts what
// further placements would do; fixed intrinsics are refused, naming rig.yaml.
TEST_F(PtCalibrateImages, AWebcamWithoutIntrinsicsIsCalibratedWithItsCamera) {
  const fs::path dataset = copy(render("webcam", 42));
  std::string rig = testing::slurp(dataset / "rig.yaml");
  for (const char* key : {"fx", "fy", "cx", "cy", "distortion"}) {
    const std::size_t at = rig.find(std::string("  ") + key + ":");
    ASSERT_NE(at, std::string::npos) << key;
    rig.erase(at, rig.find('\n', at) - at + 1);
  }
  std::ofstream(dataset / "rig.yaml") << rig;
  const fs::path calib = dir_.path() / "c.yaml";
  ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --method bundle --out " + calib.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("intrinsics estimated from 40 frames by calibrateCamera"), std::string::npos) << r.out;
  // Issue 33: from one board placement the summary forecasts what three more would do.
  EXPECT_NE(r.out.find("from one board placement: 3 more (distance factor:turn deg 0.5:0,1:45,1:-45, 120 frames"),
            std::string::npos) << r.out;
  const io::Calibration result = io::read_calibration(calib);
  const PinholeCamera truth = io::read_calibration(dataset / "truth.yaml").model.camera;
  ASSERT_TRUE(result.camera && result.camera->sigma);
  EXPECT_EQ(result.camera->source, "estimated");
  const std::array<double, 9>& sigma = *result.camera->sigma;
  EXPECT_LT(std::abs(result.model.camera.fx - truth.fx), 3 * sigma[0]);
  EXPECT_LT(std::abs(result.model.camera.fy - truth.fy), 3 * sigma[1]);
  EXPECT_LT(std::abs(result.model.camera.cx - truth.cx), 3 * sigma[2]);
  EXPECT_LT(std::abs(result.model.camera.cy - truth.cy), 3 * sigma[3]);
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + calib.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::read_calibration(calib).camera->source, "estimated");
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --intrinsics fixed --out " + (dir_.path() / "f.yaml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("rig.yaml: its camera gives only the image size"), std::string::npos) << r.err;
}

TEST_F(PtCalibrateImages, AFrameWithoutTheBoardIsSkippedWithAWarningNamingIt) {
  const fs::path dataset = copy(render("desk", 42));
  const cv::Mat blank(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::imwrite((dataset / "color/frame_005.png").string(), blank);
  const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + (dir_.path() / "c.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: color/frame_005.png: no board found"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("board found in 31 of 32 frames"), std::string::npos) << r.out;
}

// --detect-only: the board searched in every frame and the corners written, without a fit
// (and without --out): a camera set-up checked before a calibration is attempted.
TEST_F(PtCalibrateImages, DetectOnlyFindsTheBoardAndWritesTheCornersWithoutCalibrating) {
  const fs::path dataset = copy(render("desk", 42));
  const cv::Mat blank(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::imwrite((dataset / "color/frame_005.png").string(), blank);
  const fs::path corners = dir_.path() / "found.csv";
  const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --detect-only --save-corners " + corners.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("board found in 31 of 32 frames"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("warning: color/frame_005.png: no board found"), std::string::npos) << r.err;
  const io::Dataset read = io::read_dataset(dataset);
  EXPECT_EQ(io::parse_corners(testing::slurp(corners), corners.string(), read.rig, read.frames).size(),
            std::size_t(31 * read.rig.board.corner_count()));
  const ToolRun no_out = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string());
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_NE(no_out.err.find("--out is needed"), std::string::npos) << no_out.err;
  const ToolRun corners_only = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --detect-only --corners-only");
  EXPECT_EQ(corners_only.exit_code, 2);
  EXPECT_NE(corners_only.err.find("--detect-only finds the board in the images"), std::string::npos) << corners_only.err;
}

TEST_F(PtCalibrateImages, BadImagesStopWithTheFileNamedAndWriteNothing) {
  const fs::path desk = render("desk", 42);
  const fs::path paper = render("paper", 41);
  const cv::Mat blank(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
  struct Case {
    const char* name;
    fs::path dataset;
    std::function<void(const fs::path&)> damage;
    const char* message;
  };
  const Case cases[] = {
      {"rest frame without the board", desk,
       [&](const fs::path& d) { cv::imwrite((d / "color/frame_000.png").string(), blank); },
       "color/frame_000.png: the rest frame must show the whole board (color/frame_000.png: no board found (or only "
       "part of it in view); frame 0 skipped); if it does, rig.yaml's board size (9 x 6 inner corners) may not be the "
       "board's"},
      // rig.yaml's board one corner smaller each way than the desk's 9 x 6: the rest frame,
      // searched first (about a second: the detectors search the image at 960 px), stops the
      // run saying which board is in view, before any other frame is searched.
      {"board size one corner off", desk,
       [](const fs::path& d) {
         std::string rig = testing::slurp(d / "rig.yaml");
         for (const char* key : {"cols: ", "rows: "}) {
           const std::size_t at = rig.find(key) + std::strlen(key);
           const std::size_t end = rig.find('\n', at);
           rig.replace(at, end - at, std::to_string(std::stoi(rig.substr(at, end - at)) - 1));
         }
         std::ofstream(d / "rig.yaml", std::ios::binary) << rig;
         fs::remove(d / "corners.csv");  // its corners would be refused first, as off the board
       },
       "the image shows a board of 9 x 6 inner corners, and rig.yaml's board is 8 x 5: if that is the whole board, "
       "set board.cols: 9 and board.rows: 6"},
      {"corrupt PNG", desk,
       [](const fs::path& d) { fs::resize_file(d / "color/frame_003.png", 200); },
       "color/frame_003.png: cannot be decoded"},
      {"missing image", desk, [](const fs::path& d) { fs::remove(d / "color/frame_004.png"); }, "frame_004.png"},
      {"depth of the wrong bit depth", paper,
       [](const fs::path& d) {
         cv::imwrite((d / "depth/frame_002.png").string(), cv::Mat(1080, 1920, CV_8UC1, cv::Scalar(7)));
       },
       "depth/frame_002.png"},
      {"depth all zero", paper,
       [](const fs::path& d) {
         cv::imwrite((d / "depth/frame_000.png").string(), cv::Mat(1080, 1920, CV_16UC1, cv::Scalar(0)));
       },
       "depth/frame_000.png: no depth at any of the board's corners in the rest frame"},
      {"depth of the wrong size", paper,
       [](const fs::path& d) {
         cv::imwrite((d / "depth/frame_006.png").string(), cv::Mat(540, 960, CV_16UC1, cv::Scalar(2000)));
       },
       "depth/frame_006.png"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path dataset = dir_.path() / (std::string("case-") + c.name);
    fs::copy(c.dataset, dataset, fs::copy_options::recursive);
    c.damage(dataset);
    const fs::path calib = dir_.path() / "never.yaml";
    const fs::path corners = dir_.path() / "never.csv";
    const fs::path report = dir_.path() / "never-report";
    const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset '" + dataset.string() + "' --out " + calib.string() +
                                                 " --save-corners " + corners.string() + " --report-dir " + report.string());
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(calib));
    EXPECT_FALSE(fs::exists(corners));
    EXPECT_FALSE(fs::exists(report));
  }
}

}  // namespace
}  // namespace pantilt
