// Corner identity across frames (corner_order.hpp): a detection reordered by any of the
// grid's symmetries is put back into the reference's order, over many random board poses;
// the rest frame's order is the upright board's; an orientation no symmetry matches clearly
// is reported undecided.
#include "pantilt/vision/corner_order.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "pantilt/sim/random.hpp"

namespace pantilt::vision {
namespace {

/// A cols x rows grid seen in the image: spacing px, turned by `angle`, centred at `centre`,
/// with a little perspective-like shear so that no two symmetries coincide by accident.
std::vector<Eigen::Vector2d> grid(int cols, int rows, double spacing, double angle, const Eigen::Vector2d& centre,
                                  double shear) {
  std::vector<Eigen::Vector2d> pixels;
  const Eigen::Matrix2d rotation = Eigen::Rotation2Dd(angle).toRotationMatrix();
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d local((c - (cols - 1) / 2.0) * spacing, (r - (rows - 1) / 2.0) * spacing);
      pixels.push_back(centre + rotation * Eigen::Vector2d(local.x() * (1 + shear * local.y() / 1000), local.y()));
    }
  }
  return pixels;
}

TEST(CornerOrder, EverySymmetryOfADetectionIsUndoneAgainstANearbyReference) {
  sim::Rng rng(11);
  for (const auto& [cols, rows] : {std::pair{10, 7}, std::pair{9, 6}, std::pair{6, 6}, std::pair{7, 7}}) {
    for (int trial = 0; trial < 50; ++trial) {
      const double angle = sim::uniform(rng, -0.3, 0.3);
      const Eigen::Vector2d centre(sim::uniform(rng, 400, 1500), sim::uniform(rng, 300, 800));
      const double spacing = sim::uniform(rng, 25, 60);
      const std::vector<Eigen::Vector2d> reference = grid(cols, rows, spacing, angle, centre, 0.1);
      // The next frame: moved by up to two board widths, turned a little, scaled a little.
      const std::vector<Eigen::Vector2d> truth =
          grid(cols, rows, spacing * sim::uniform(rng, 0.9, 1.1), angle + sim::uniform(rng, -0.1, 0.1),
               centre + Eigen::Vector2d(sim::uniform(rng, -2, 2), sim::uniform(rng, -1, 1)) * cols * spacing, 0.12);
      for (const std::vector<int>& symmetry : grid_symmetries(cols, rows)) {
        const OrderMatch match = order_like(reorder(truth, symmetry), reference, cols, rows);
        ASSERT_TRUE(match.decided) << cols << "x" << rows << " trial " << trial << ": " << match.best_px << " vs "
                                   << match.second_px;
        EXPECT_EQ(reorder(reorder(truth, symmetry), match.map), truth) << cols << "x" << rows << " trial " << trial;
      }
    }
  }
}

TEST(CornerOrder, TheRestFrameIsUprightWhicheverWayTheDetectorListedIt) {
  for (const auto& [cols, rows] : {std::pair{10, 7}, std::pair{6, 6}}) {
    const std::vector<Eigen::Vector2d> upright = grid(cols, rows, 40, 0.05, Eigen::Vector2d(900, 500), 0.0);
    for (const std::vector<int>& symmetry : grid_symmetries(cols, rows)) {
      const std::vector<Eigen::Vector2d> detected = reorder(upright, symmetry);
      const std::vector<Eigen::Vector2d> ordered = reorder(detected, order_rest_frame(detected, cols, rows));
      EXPECT_EQ(ordered, upright) << cols << "x" << rows;
    }
  }
}

TEST(CornerOrder, ASquareBoardTurnedByFortyFiveDegreesIsUndecided) {
  const std::vector<Eigen::Vector2d> reference = grid(6, 6, 40, 0.0, Eigen::Vector2d(900, 500), 0.0);
  const std::vector<Eigen::Vector2d> turned = grid(6, 6, 40, M_PI / 4, Eigen::Vector2d(900, 500), 0.0);
  const OrderMatch match = order_like(turned, reference, 6, 6);
  EXPECT_FALSE(match.decided) << match.best_px << " vs " << match.second_px;
}

}  // namespace
}  // namespace pantilt::vision
