/// @file checkerboard.hpp
/// The calibration target: a flat checkerboard of `cols` x `rows` inner corners (x along the
/// columns, y along the rows) whose squares are `square_m` wide. Board frame: origin at inner
/// corner (row 0, col 0), x along the columns, y along the rows, z into the board (away from a
/// camera that sees it), as OpenCV's object points. Corners are numbered row-major
/// (index row * cols + col) wherever a list holds a whole board.
///
/// The one board type of the library: rig.yaml's board, the calibrator's input and the
/// synthetic rig all hold this.
#pragma once

#include <Eigen/Core>

namespace pantilt {

struct Checkerboard {
  int cols = 0;  ///< inner corners along x
  int rows = 0;  ///< inner corners along y
  double square_m = 0.0;

  /// The inner corner (row, col) in the board frame.
  Eigen::Vector3d corner_m(int row, int col) const { return Eigen::Vector3d(col * square_m, row * square_m, 0.0); }
  int corner_count() const { return cols * rows; }
  /// The row-major index of corner (row, col).
  int index(int row, int col) const { return row * cols + col; }
  bool contains(int row, int col) const { return row >= 0 && row < rows && col >= 0 && col < cols; }
};

}  // namespace pantilt
