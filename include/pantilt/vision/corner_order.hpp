/// @file corner_order.hpp
/// One corner identity across frames. A detector returns a cols x rows board in rows of
/// `cols`, but from whichever end it started: OpenCV's two detectors run in opposite orders,
/// and a board can come back turned by 180 deg (or 90 deg when it is square) or mirrored.
/// The rest frame fixes the order (corner (0, 0) the one nearest the image's top-left, the
/// columns running to the right of the rows as on an upright board, whichever way the
/// detector listed them); every other frame takes the grid symmetry that
/// best matches an already ordered frame near it in pulses, after removing the boards'
/// centroids, and an order that no symmetry matches clearly is an error. Eigen only.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace pantilt::vision {

/// The grid's symmetries as index maps: reordered[i] = pixels[map[i]], index = row * cols +
/// col. Rectangular: identity, 180 deg, and the two mirrors; square: the eight of the square.
std::vector<std::vector<int>> grid_symmetries(int cols, int rows);

/// The reordering of the rest frame's detection: (0, 0) nearest the top-left, columns to the
/// right of rows.
std::vector<int> order_rest_frame(const std::vector<Eigen::Vector2d>& pixels, int cols, int rows);

/// reordered[i] = items[map[i]].
template <typename T>
std::vector<T> reorder(const std::vector<T>& items, const std::vector<int>& map) {
  std::vector<T> out;
  out.reserve(map.size());
  for (const int i : map) out.push_back(items[std::size_t(i)]);
  return out;
}

/// How well a detection matched a reference frame.
struct OrderMatch {
  std::vector<int> map;    ///< the reordering chosen
  double best_px = 0.0;    ///< mean corner distance (centroids removed) of the chosen symmetry
  double second_px = 0.0;  ///< of the next best
  bool decided = false;    ///< best_px clearly below second_px (under half of it)
};

/// Reorders `pixels` to match `reference` (already in canonical order).
OrderMatch order_like(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector2d>& reference,
                      int cols, int rows);

}  // namespace pantilt::vision
