// The synthetic rig's observation level against its own truth: the rest frame is the world,
// servos behave as specified, noise has the specified spread, sweeps keep the board in view.
#include "pantilt/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "pantilt/core/error.hpp"
#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/core/units.hpp"
#include "support/eigen_near.hpp"

namespace pantilt::sim {
namespace {

TEST(Scenario, RestFrameIsTheWorldAndOnlyItHasBothRestPulses) {
  for (const Scenario& s : {paper_scenario(1), desk_scenario(1), webcam_scenario(1), random_scenario(5)}) {
    const std::vector<FrameObservation> frames = observe_sweep(s);
    ASSERT_EQ(int(frames.size()), 1 + s.pan_frames + s.tilt_frames + s.mixed_frames) << s.name;
    EXPECT_EQ(frames[0].true_angles.pan_rad, 0.0);
    EXPECT_EQ(frames[0].true_angles.tilt_rad, 0.0);
    for (const CornerObservation& c : frames[0].corners) {
      EXPECT_EIGEN_NEAR(c.true_camera_m, (s.world_T_board * s.board.corner_m(c.row, c.col)).eval(), 1e-12);
    }
    for (std::size_t k = 1; k < frames.size(); ++k) {
      EXPECT_FALSE(frames[k].pan_us == s.pan_nominal.rest_us() && frames[k].tilt_us == s.tilt_nominal.rest_us());
    }
  }
}

TEST(Scenario, PaperSweepIs28PanAnd10TiltFramesAfterRest) {
  const Scenario s = paper_scenario(1);
  const auto pulses = sweep_pulses(s);
  ASSERT_EQ(pulses.size(), 39u);
  for (int k = 1; k <= 28; ++k) EXPECT_EQ(pulses[std::size_t(k)].second, 1500.0);
  for (int k = 29; k < 39; ++k) EXPECT_EQ(pulses[std::size_t(k)].first, 1500.0);
  // End to end: about +-20 deg of pan and +-12 deg of tilt keep the 1.25 m board in view.
  EXPECT_GT(rad_to_deg(s.pan_nominal.angle_rad(pulses[28].first) - s.pan_nominal.angle_rad(pulses[1].first)), 35.0);
  EXPECT_GT(rad_to_deg(s.tilt_nominal.angle_rad(pulses[38].second) - s.tilt_nominal.angle_rad(pulses[29].second)), 20.0);
}

TEST(Scenario, DiagonalPosesTakeTheWholeBoardToEachCornerOfTheImage) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    for (Scenario s : {webcam_scenario(seed), desk_scenario(seed), random_scenario(seed)}) {
      s.mixed_frames = 8;
      const std::vector<FrameObservation> frames = observe_sweep(s);
      const PinholeCamera& camera = s.truth.camera;
      const std::size_t cross = std::size_t(1 + s.pan_frames + s.tilt_frames);
      ASSERT_EQ(frames.size(), cross + 8);
      std::array<int, 4> quadrants{};
      // How near the board's corners come to the image's corners, in image widths, over the
      // cross and over the diagonal poses.
      std::array<double, 2> nearest_corner{HUGE_VAL, HUGE_VAL};
      for (std::size_t k = 0; k < frames.size(); ++k) {
        const FrameObservation& f = frames[k];
        if (k >= cross) {
          EXPECT_NE(f.pan_us, s.truth.pan_servo.rest_us());
          EXPECT_NE(f.tilt_us, s.truth.tilt_servo.rest_us());
        }
        Eigen::Vector2d centre = Eigen::Vector2d::Zero();
        for (const CornerObservation& c : f.corners) {
          EXPECT_GT(c.true_pixel.x(), 0.0);
          EXPECT_LT(c.true_pixel.x(), camera.width);
          EXPECT_GT(c.true_pixel.y(), 0.0);
          EXPECT_LT(c.true_pixel.y(), camera.height);
          centre += c.true_pixel / double(f.corners.size());
          for (const double x : {0.0, double(camera.width)}) {
            for (const double y : {0.0, double(camera.height)}) {
              double& nearest = nearest_corner[k < cross ? 0 : 1];
              nearest = std::min(nearest, (c.true_pixel - Eigen::Vector2d(x, y)).norm() / camera.width);
            }
          }
        }
        if (k >= cross) ++quadrants[std::size_t((centre.x() > camera.cx ? 1 : 0) + (centre.y() > camera.cy ? 2 : 0))];
      }
      for (const int q : quadrants) EXPECT_GE(q, 1) << s.name << " seed " << seed;
      // On the presets the board's corners come 35 % nearer the image's corners than the cross
      // takes them (0.135 against 0.21 image widths on the webcam); a random rig's skew and
      // offsets can make one diagonal the limit for all of them.
      if (s.name != "random") {
        EXPECT_LT(nearest_corner[1], 0.7 * nearest_corner[0]) << s.name << " seed " << seed;
      }
    }
  }
}

// Further stations: the board turned about the true pan axis, right then left, each swept
// like station 0 about its own pan pulse; every frame sees the whole board in the image, and
// neighbouring stations' pan ranges share 10 deg (nominal gain aside, the true map's).
TEST(Scenario, FurtherStationsTurnTheBoardAboutThePanAxisAndShareTenDegrees) {
  for (Scenario s : {paper_scenario(1), desk_scenario(2), random_scenario(7)}) {
    s.stations = 3;
    const std::vector<FrameObservation> frames = observe_sweep(s);
    std::vector<int> stations;
    for (const SweepPose& pose : sweep_poses(s)) stations.push_back(pose.station);
    ASSERT_EQ(frames.size(), stations.size());
    const std::size_t per_station = std::size_t(1 + s.pan_frames + s.tilt_frames);
    ASSERT_EQ(frames.size(), per_station * 3 + std::size_t(s.mixed_frames) * 1) << s.name;
    std::array<std::pair<double, double>, 3> range{};  // pan angle, deg, per station
    for (auto& r : range) r = {HUGE_VAL, -HUGE_VAL};
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const FrameObservation& f = frames[k];
      EXPECT_EQ(f.station, stations[k]);
      const double pan_deg = rad_to_deg(s.truth.pan_servo.angle_rad(f.pan_us));
      range[std::size_t(f.station)] = {std::min(range[std::size_t(f.station)].first, pan_deg),
                                       std::max(range[std::size_t(f.station)].second, pan_deg)};
      for (const CornerObservation& c : f.corners) {
        EXPECT_GT(c.true_pixel.x(), 0.0) << s.name << " frame " << k;
        EXPECT_LT(c.true_pixel.x(), s.truth.camera.width) << s.name << " frame " << k;
      }
    }
    EXPECT_NEAR(range[0].second - range[1].first, 10.0, 0.5) << s.name;  // station 1 to the right
    EXPECT_NEAR(range[2].second - range[0].first, 10.0, 0.5) << s.name;  // station 2 to the left
    const std::vector<StationTurn> turns = station_turns(s);
    ASSERT_EQ(turns.size(), 3u);
    EXPECT_NEAR(rad_to_deg(turns[1].pan_rad), -rad_to_deg(turns[2].pan_rad), 1e-9);
    EXPECT_EQ(turns[1].tilt_rad, 0.0);
  }
}

// Tilt stations: after one pan station, the board turned about the true tilt axis, up then
// down, each swept like station 0 about its own tilt pulse; neighbouring stations' tilt ranges
// share 10 deg, and at each tilt station's centre pose the board is where station 0's is at
// rest (the fast level keeps every corner, in view or not: the pan sweep at a tilt station
// may take the board's corner to the image's edge).
TEST(Scenario, TiltStationsTurnTheBoardAboutTheTiltAxisAndShareTenDegrees) {
  for (Scenario s : {paper_scenario(1), desk_scenario(2), random_scenario(7)}) {
    s.stations = 2;
    s.tilt_stations = 2;
    s.mixed_frames = 0;
    ASSERT_EQ(station_count(s), 4);
    const std::vector<FrameObservation> frames = observe_sweep(s);
    std::array<std::pair<double, double>, 4> range{};  // tilt angle, deg, per station
    for (auto& r : range) r = {HUGE_VAL, -HUGE_VAL};
    for (const FrameObservation& f : frames) {
      const double tilt_deg = rad_to_deg(s.truth.tilt_servo.angle_rad(f.tilt_us));
      range[std::size_t(f.station)] = {std::min(range[std::size_t(f.station)].first, tilt_deg),
                                       std::max(range[std::size_t(f.station)].second, tilt_deg)};
    }
    EXPECT_NEAR(range[0].second - range[2].first, 10.0, 0.5) << s.name;  // station 2 above
    EXPECT_NEAR(range[3].second - range[0].first, 10.0, 0.5) << s.name;  // station 3 below
    const std::vector<StationTurn> turns = station_turns(s);
    EXPECT_EQ(turns[2].pan_rad, 0.0);
    EXPECT_NEAR(turns[2].tilt_rad, -turns[3].tilt_rad, 1e-12);
    // The first frame of station 2 (its centre pose), servos without backlash, deadband or
    // jitter: the board as station 0's rest frame saw it, to the pulse step (0.25 us at up to
    // 0.11 deg/us: under 0.5 px at these focal lengths, both joints).
    Scenario exact = s;
    exact.pan_behaviour = exact.tilt_behaviour = {};
    const std::vector<FrameObservation> exact_frames = observe_sweep(exact);
    for (const FrameObservation& f : exact_frames) {
      if (f.station != 2) continue;
      EXPECT_LT((f.corners[0].true_pixel - exact_frames[0].corners[0].true_pixel).norm(), 1.0) << s.name;
      break;
    }
  }
}

// Placements: the board nearer and turned to face the camera obliquely, numbered after the
// turned stations, each swept from rest as station 0 is (a later return to rest), every
// corner in the image; its centre at the factor of station 0's distance along the same line,
// turned about its own vertical by the angle asked for.
TEST(Scenario, PlacementsMoveAndTurnTheBoardAndAreSweptAboutRest) {
  for (Scenario s : {webcam_scenario(1), paper_scenario(2), desk_scenario(3)}) {
    s.stations = 2;
    s.placements = {{0.6, 0.0}, {1.0, 40.0}};
    ASSERT_EQ(station_count(s), 4);
    const Checkerboard& b = s.board;
    const auto centre_of = [&](const Eigen::Isometry3d& board) {
      return Eigen::Vector3d(board * (0.5 * (b.corner_m(0, 0) + b.corner_m(b.rows - 1, b.cols - 1))));
    };
    const Eigen::Vector3d centre = centre_of(s.world_T_board);
    EXPECT_LT((centre_of(station_board(s, 2)) - 0.6 * centre).norm(), 1e-12) << s.name;
    EXPECT_LT((centre_of(station_board(s, 3)) - centre).norm(), 1e-12) << s.name;
    const double turn = std::acos(station_board(s, 3).linear().col(2).dot(s.world_T_board.linear().col(2)));
    EXPECT_NEAR(rad_to_deg(turn), 40.0, 1e-9) << s.name;
    const std::vector<FrameObservation> frames = observe_sweep(s);
    std::array<int, 4> count{};
    for (const FrameObservation& f : frames) {
      if (f.station >= 2 && count[std::size_t(f.station)] == 0) {
        EXPECT_TRUE(f.pan_us == s.truth.pan_servo.rest_us() && f.tilt_us == s.truth.tilt_servo.rest_us())
            << s.name << " frame " << f.frame << ": a placement's sweep starts at rest";
      }
      ++count[std::size_t(f.station)];
      if (f.station >= 2) {
        EXPECT_TRUE(f.world_T_board.isApprox(station_board(s, f.station))) << s.name;
      }
      for (const CornerObservation& c : f.corners) {
        EXPECT_GT(c.true_pixel.x(), 0.0) << s.name << " frame " << f.frame;
        EXPECT_LT(c.true_pixel.x(), s.truth.camera.width) << s.name << " frame " << f.frame;
        EXPECT_GT(c.true_pixel.y(), 0.0) << s.name << " frame " << f.frame;
        EXPECT_LT(c.true_pixel.y(), s.truth.camera.height) << s.name << " frame " << f.frame;
      }
    }
    EXPECT_EQ(count[2], count[0]) << s.name;
    EXPECT_EQ(count[3], count[0]) << s.name;
  }
  // A board that cannot be seen at rest is refused, naming the placement.
  Scenario far = desk_scenario(1);
  far.placements = {{0.2, 0.0}};
  try {
    observe_sweep(far);
    ADD_FAILURE() << "a board too near to see was swept";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("board placement 1 (0.2 of the distance, turned 0 deg)"), std::string::npos) << e.what();
  }
}

// The nearer placement a live session asks for (distance_placement_factor, from the corners at
// rest alone) is wholly in view where the synthetic rig puts it (the board with its margin,
// perspective and lens), and not much farther than the nearest that is (a scan in 0.05 steps):
// over random rigs and webcams, boards turned up to 25 deg, some of which cannot come to half
// their distance in view.
TEST(Scenario, TheNearerPlacementIsAsNearAsTheBoardFitsInView) {
  int nearer_than_half = 0, cases = 0;
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    for (const Scenario& s : {random_scenario(seed), random_webcam_scenario(seed)}) {
      const std::vector<FrameObservation> at_rest = observe_sweep(s);
      std::vector<Eigen::Vector2d> corners;
      for (const CornerObservation& c : at_rest.front().corners) corners.push_back(c.true_pixel);
      ASSERT_EQ(int(corners.size()), s.board.corner_count()) << s.name << " " << seed;
      const double asked = distance_placement_factor(corners, s.board.cols, s.truth.camera.width, s.truth.camera.height);
      const auto in_view = [&](double factor) {
        Scenario placed = s;
        placed.placements = {{factor, 0.0}};
        try {
          observe_sweep(placed);
          return true;
        } catch (const InputError&) {
          return false;
        }
      };
      EXPECT_TRUE(in_view(asked)) << s.name << " seed " << seed << ": asked " << asked;
      if (asked > 1.0) continue;  // farther: the board nearly fills the view
      double nearest = 0.5;
      while (nearest < 1.0 && !in_view(nearest)) nearest += 0.05;
      EXPECT_LE(asked, nearest + 0.151) << s.name << " seed " << seed;
      nearer_than_half += asked > 0.5;
      ++cases;
    }
  }
  EXPECT_GE(cases, 24);
  EXPECT_GE(nearer_than_half, 2) << "too few boards that cannot come to half their distance: the rule is not exercised";
}

TEST(Scenario, ServosSettleWithBacklashAgainstTheDirectionOfApproach) {
  Scenario s = paper_scenario(2);
  s.pan_behaviour = {4.0, 0.0, 0.0};
  s.tilt_behaviour = {};
  const std::vector<FrameObservation> frames = observe_sweep(s);
  // The pan sweep moves down to its start, then up: later frames settle 2 us short.
  for (int k = 2; k <= s.pan_frames; ++k) {
    const FrameObservation& f = frames[std::size_t(k)];
    EXPECT_NEAR(f.true_angles.pan_rad, s.truth.pan_servo.angle_rad(f.pan_us - 2.0), 1e-12);
    EXPECT_EQ(f.true_angles.tilt_rad, 0.0);  // not commanded: holds
  }
  EXPECT_NEAR(frames[1].true_angles.pan_rad, s.truth.pan_servo.angle_rad(frames[1].pan_us + 2.0), 1e-12);
  // Back at the rest pulse for the tilt sweep, pan is 2 us off zero: not exactly at rest.
  const FrameObservation& tilt_frame = frames[std::size_t(s.pan_frames + 1)];
  EXPECT_NEAR(tilt_frame.true_angles.pan_rad, s.truth.pan_servo.angle_rad(1500.0 + 2.0), 1e-12);
  // The true gain is the preset's +3 %, not the nominal one.
  EXPECT_NEAR(s.truth.pan_servo.gain_rad_per_us() / s.pan_nominal.gain_rad_per_us(), 1.03, 1e-12);
}

TEST(Scenario, PixelAndDepthNoiseHaveTheirSpread) {
  Scenario s = paper_scenario(3);
  s.sensor.pixel_sigma_px = 0.5;
  double pixel_sum = 0.0;
  double depth_sum = 0.0;
  int n = 0;
  for (int seed = 0; seed < 5; ++seed) {
    s.seed = std::uint64_t(seed);
    for (const FrameObservation& f : observe_sweep(s)) {
      for (const CornerObservation& c : f.corners) {
        pixel_sum += (c.pixel - c.true_pixel).squaredNorm() / 2;
        // Along the optical axis the 3D error is the depth error at (almost) the true z.
        const double dz = c.camera_m.z() - s.truth.camera.unproject(c.pixel, c.true_camera_m.z()).z();
        depth_sum += dz * dz / (depth_sigma_m(c.true_camera_m.z()) * depth_sigma_m(c.true_camera_m.z()));
        ++n;
      }
    }
  }
  // n ~ 13,650 samples: the sample standard deviation is within ~1 % of sigma; allow 5 %.
  EXPECT_NEAR(std::sqrt(pixel_sum / n), 0.5, 0.025);
  EXPECT_NEAR(std::sqrt(depth_sum / n), 1.0, 0.05);
}

TEST(Scenario, IntegerDepthLookupPutsCornersOnIntegerPixelRays) {
  Scenario s = paper_scenario(4);
  s.sensor.integer_depth_lookup = true;
  const std::vector<FrameObservation> frames = observe_sweep(s);
  for (const CornerObservation& c : frames[5].corners) {
    const Eigen::Vector2d pixel = s.truth.camera.project(c.camera_m);
    EXPECT_NEAR(pixel.x(), std::round(pixel.x()), 1e-6);
    EXPECT_NEAR(pixel.y(), std::round(pixel.y()), 1e-6);
  }
}

TEST(Scenario, SameSeedSameObservations) {
  const auto a = observe_sweep(paper_scenario(6));
  const auto b = observe_sweep(paper_scenario(6));
  const auto c = observe_sweep(paper_scenario(7));
  EXPECT_EQ(a[10].corners[3].camera_m, b[10].corners[3].camera_m);
  EXPECT_NE(a[10].corners[3].camera_m, c[10].corners[3].camera_m);
}

TEST(Scenario, RandomRigsSweepMoreThanTenDegreesWithTheBoardInView) {
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const Scenario s = random_scenario(seed);
    const auto frames = observe_sweep(s);
    const FrameObservation& pan_first = frames[1];
    const FrameObservation& pan_last = frames[std::size_t(s.pan_frames)];
    const FrameObservation& tilt_first = frames[std::size_t(s.pan_frames + 1)];
    const FrameObservation& tilt_last = frames.back();
    EXPECT_GT(rad_to_deg(pan_last.true_angles.pan_rad - pan_first.true_angles.pan_rad), 10.0) << "seed " << seed;
    EXPECT_GT(rad_to_deg(tilt_last.true_angles.tilt_rad - tilt_first.true_angles.tilt_rad), 10.0) << "seed " << seed;
    for (const FrameObservation& f : frames) {
      for (const CornerObservation& c : f.corners) {
        EXPECT_TRUE(c.true_pixel.x() > 0 && c.true_pixel.x() < s.truth.camera.width && c.true_pixel.y() > 0 &&
                    c.true_pixel.y() < s.truth.camera.height)
            << "seed " << seed << " frame " << f.frame;
      }
    }
  }
}

TEST(Scenario, UnknownPresetIsAnError) { EXPECT_THROW(scenario_by_name("garden", 1), InputError); }

}  // namespace
}  // namespace pantilt::sim
