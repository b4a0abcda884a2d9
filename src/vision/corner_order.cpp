// Grid symmetries and the canonical corner order (corner_order.hpp).
#include "pantilt/vision/corner_order.hpp"

#include <algorithm>
#include <cmath>

namespace pantilt::vision {

namespace {

/// (row, col) of the new grid -> (row, col) of the old, for each symmetry.
std::vector<int> index_map(int cols, int rows, int symmetry) {
  std::vector<int> map(std::size_t(cols * rows));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      int rr = r;
      int cc = c;
      switch (symmetry) {
        case 0: break;                                           // identity
        case 1: rr = rows - 1 - r; cc = cols - 1 - c; break;     // 180 deg
        case 2: cc = cols - 1 - c; break;                        // mirror across the columns
        case 3: rr = rows - 1 - r; break;                        // mirror across the rows
        case 4: rr = c; cc = r; break;                           // transpose (square only)
        case 5: rr = c; cc = cols - 1 - r; break;                // 90 deg
        case 6: rr = rows - 1 - c; cc = r; break;                // 270 deg
        default: rr = rows - 1 - c; cc = cols - 1 - r; break;    // anti-transpose
      }
      map[std::size_t(r * cols + c)] = rr * cols + cc;
    }
  }
  return map;
}

Eigen::Vector2d centroid(const std::vector<Eigen::Vector2d>& pixels) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : pixels) sum += p;
  return sum / double(pixels.size());
}

/// The image-plane orientation of the grid: the sign of (col direction) x (row direction).
double handedness(const std::vector<Eigen::Vector2d>& p, int cols, int rows) {
  const Eigen::Vector2d along_col = p[std::size_t(cols - 1)] - p[0];
  const Eigen::Vector2d along_row = p[std::size_t((rows - 1) * cols)] - p[0];
  return along_col.x() * along_row.y() - along_col.y() * along_row.x();
}

}  // namespace

std::vector<std::vector<int>> grid_symmetries(int cols, int rows) {
  std::vector<std::vector<int>> maps;
  for (int s = 0; s < (cols == rows ? 8 : 4); ++s) maps.push_back(index_map(cols, rows, s));
  return maps;
}

std::vector<int> order_rest_frame(const std::vector<Eigen::Vector2d>& pixels, int cols, int rows) {
  std::vector<int> best;
  double best_score = HUGE_VAL;
  for (const std::vector<int>& map : grid_symmetries(cols, rows)) {
    const std::vector<Eigen::Vector2d> candidate = reorder(pixels, map);
    // Columns to the right of rows, as an upright board reads (y runs down the image).
    if (handedness(candidate, cols, rows) <= 0) continue;
    const double score = candidate[0].x() + candidate[0].y();
    if (score < best_score) {
      best_score = score;
      best = map;
    }
  }
  return best;
}

OrderMatch order_like(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector2d>& reference,
                      int cols, int rows) {
  const Eigen::Vector2d reference_centre = centroid(reference);
  const Eigen::Vector2d centre = centroid(pixels);
  OrderMatch match;
  match.best_px = match.second_px = HUGE_VAL;
  for (const std::vector<int>& map : grid_symmetries(cols, rows)) {
    const std::vector<Eigen::Vector2d> candidate = reorder(pixels, map);
    double sum = 0.0;
    for (std::size_t i = 0; i < candidate.size(); ++i) {
      sum += ((candidate[i] - centre) - (reference[i] - reference_centre)).norm();
    }
    const double mean = sum / double(candidate.size());
    if (mean < match.best_px) {
      match.second_px = match.best_px;
      match.best_px = mean;
      match.map = map;
    } else if (mean < match.second_px) {
      match.second_px = mean;
    }
  }
  match.decided = match.best_px < 0.5 * match.second_px;
  return match;
}

}  // namespace pantilt::vision
