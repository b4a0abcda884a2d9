// detect_board(): the classic detector with a fast rejection of frames without a board, then
// the sector-based detector, both on the image reduced to at most 960 px; the corners of
// either refined at full resolution with a window sized from the corner spacing, by cornerSubPix
// and then by fit_corner's model of the window; corners too near the border for the refinement
// count as a board cut off. board_in_view(): the
// sector-based detector's board of any size, for telling the user the size in view.
#include "pantilt/vision/board_detection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "pantilt/core/units.hpp"

namespace pantilt::vision {

double board_image_noise(const cv::Mat& grey, const std::vector<Eigen::Vector2d>& pixels, int cols, int rows) {
  double sum = 0.0;
  long count = 0;
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      const Eigen::Vector2d& p00 = pixels[std::size_t(r * cols + c)];
      const Eigen::Vector2d& p01 = pixels[std::size_t(r * cols + c + 1)];
      const Eigen::Vector2d& p10 = pixels[std::size_t((r + 1) * cols + c)];
      const Eigen::Vector2d& p11 = pixels[std::size_t((r + 1) * cols + c + 1)];
      const Eigen::Vector2d centre = (p00 + p01 + p10 + p11) / 4;
      // The inner half of the square: a quarter of its shortest side either way of its centre.
      const double side = std::min({(p01 - p00).norm(), (p11 - p10).norm(), (p10 - p00).norm(), (p11 - p01).norm()});
      const int half = int(std::floor(side / 4));
      if (half < 1) continue;
      const int u0 = int(std::lround(centre.x()));
      const int v0 = int(std::lround(centre.y()));
      for (int v = std::max(1, v0 - half); v <= std::min(grey.rows - 2, v0 + half); ++v) {
        for (int u = std::max(1, u0 - half); u <= std::min(grey.cols - 2, u0 + half); ++u) {
          const auto at = [&](int du, int dv) { return int(grey.at<std::uint8_t>(v + dv, u + du)); };
          bool saturated = false;
          for (int dv = -1; dv <= 1; ++dv) {
            for (int du = -1; du <= 1; ++du) saturated = saturated || at(du, dv) == 0 || at(du, dv) == 255;
          }
          if (saturated) continue;
          const int response = at(-1, -1) - 2 * at(0, -1) + at(1, -1) - 2 * at(-1, 0) + 4 * at(0, 0) - 2 * at(1, 0) +
                               at(-1, 1) - 2 * at(0, 1) + at(1, 1);
          sum += std::abs(response);
          ++count;
        }
      }
    }
  }
  if (count == 0) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(kPi / 2) / 6.0 * sum / double(count);
}

double corner_spacing_px(const std::vector<Eigen::Vector2d>& pixels, int cols, int rows) {
  double spacing = HUGE_VAL;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d& p = pixels[std::size_t(r * cols + c)];
      if (c + 1 < cols) spacing = std::min(spacing, (pixels[std::size_t(r * cols + c + 1)] - p).norm());
      if (r + 1 < rows) spacing = std::min(spacing, (pixels[std::size_t((r + 1) * cols + c)] - p).norm());
    }
  }
  return spacing;
}

Eigen::Matrix2d corner_covariance(const cv::Mat& grey, const Eigen::Vector2d& corner, int half_window) {
  // The window and a pixel's border for the differences, sampled as cornerSubPix samples it
  // (bilinearly, at the corner's fraction of a pixel).
  const int side = 2 * half_window + 3;
  cv::Mat patch;
  cv::getRectSubPix(grey, cv::Size(side, side), cv::Point2f(float(corner.x()), float(corner.y())), patch, CV_32F);
  const auto at = [&](int i, int j) { return double(patch.at<float>(i, j)); };
  // 1. A and each window pixel's dq/dg = -A^-1 w (g (q - p)^T + g^T (q - p) I).
  const double coefficient = 1.0 / (half_window * half_window);
  Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
  std::vector<Eigen::Vector2d> gradients;
  std::vector<Eigen::Vector2d> offsets;  // q - p
  std::vector<double> weights;
  for (int i = 1; i < side - 1; ++i) {
    for (int j = 1; j < side - 1; ++j) {
      const Eigen::Vector2d to_corner(half_window + 1 - j, half_window + 1 - i);
      const double w = std::exp(-to_corner.squaredNorm() * coefficient);
      const Eigen::Vector2d g(at(i, j + 1) - at(i, j - 1), at(i + 1, j) - at(i - 1, j));
      a += w * g * g.transpose();
      gradients.push_back(g);
      offsets.push_back(to_corner);
      weights.push_back(w);
    }
  }
  const Eigen::Matrix2d a_inverse = a.inverse();
  // 2. dq per patch sample: each gradient is a difference of two samples either side.
  std::vector<Eigen::Vector2d> by_sample(std::size_t(side * side), Eigen::Vector2d::Zero());
  const auto sample = [&](int i, int j) -> Eigen::Vector2d& { return by_sample[std::size_t(i * side + j)]; };
  std::size_t k = 0;
  for (int i = 1; i < side - 1; ++i) {
    for (int j = 1; j < side - 1; ++j, ++k) {
      const Eigen::Vector2d& g = gradients[k];
      const Eigen::Vector2d& d = offsets[k];
      const Eigen::Matrix2d by_gradient =
          -a_inverse * weights[k] * (g * d.transpose() + g.dot(d) * Eigen::Matrix2d::Identity());
      sample(i, j + 1) += by_gradient.col(0);
      sample(i, j - 1) -= by_gradient.col(0);
      sample(i + 1, j) += by_gradient.col(1);
      sample(i - 1, j) -= by_gradient.col(1);
    }
  }
  // 3. dq per image pixel: each sample is the bilinear mix of the four pixels around it.
  const double left = corner.x() - (side - 1) / 2.0;
  const double top = corner.y() - (side - 1) / 2.0;
  const double fx = left - std::floor(left);
  const double fy = top - std::floor(top);
  const double mix[2][2] = {{(1 - fx) * (1 - fy), fx * (1 - fy)}, {(1 - fx) * fy, fx * fy}};
  std::vector<Eigen::Vector2d> by_pixel(std::size_t((side + 1) * (side + 1)), Eigen::Vector2d::Zero());
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      for (int di = 0; di < 2; ++di) {
        for (int dj = 0; dj < 2; ++dj) by_pixel[std::size_t((i + di) * (side + 1) + j + dj)] += mix[di][dj] * sample(i, j);
      }
    }
  }
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& j : by_pixel) covariance += j * j.transpose();
  return covariance;
}

CornerFit fit_corner(const cv::Mat& grey, const Eigen::Vector2d& start, const Eigen::Vector2d& along,
                     const Eigen::Vector2d& down, int half_window) {
  CornerFit fit;
  fit.pixel = start;
  // The window's pixels (centres at integer coordinates), a disc about the start; saturated
  // pixels tell only a bound, so they are left out.
  std::vector<Eigen::Vector2d> xs;
  std::vector<double> values;
  const int u0 = int(std::lround(start.x()));
  const int v0 = int(std::lround(start.y()));
  const double radius2 = double(half_window) * half_window;
  for (int v = v0 - half_window; v <= v0 + half_window; ++v) {
    for (int u = u0 - half_window; u <= u0 + half_window; ++u) {
      if (u < 0 || v < 0 || u >= grey.cols || v >= grey.rows) return fit;
      if ((Eigen::Vector2d(u, v) - start).squaredNorm() > radius2) continue;
      const int value = grey.at<std::uint8_t>(v, u);
      if (value == 0 || value == 255) continue;
      xs.emplace_back(u, v);
      values.push_back(value);
    }
  }
  const int n = int(xs.size());
  if (n < 20) return fit;
  // Parameters: corner (2), the two edges' normal angles, blur, mean, amplitude.
  using Params = Eigen::Matrix<double, 7, 1>;
  Params p;
  p << start.x(), start.y(), std::atan2(along.x(), -along.y()), std::atan2(down.x(), -down.y()), 1.0, 0.0, 0.0;
  // The model's edge terms at every pixel for one parameter vector (the normals' cos and sin
  // once; per pixel the distances to the edges and their erf): what the cost and the normal
  // equations share, so that a step's accepted evaluation serves the next iteration's Jacobian.
  struct AtPixels {
    Eigen::VectorXd d1, d2, e1, e2;
    double cost = 0.0;
  };
  const auto evaluate = [&](const Params& q, AtPixels& at) {
    const Eigen::Vector2d n1(std::cos(q(2)), std::sin(q(2))), n2(std::cos(q(3)), std::sin(q(3)));
    const double k = 1.0 / (std::sqrt(2.0) * q(4));
    at.d1.resize(n);
    at.d2.resize(n);
    at.e1.resize(n);
    at.e2.resize(n);
    at.cost = 0.0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d x = xs[std::size_t(i)] - q.head<2>();
      at.d1[i] = n1.dot(x);
      at.d2[i] = n2.dot(x);
      at.e1[i] = std::erf(k * at.d1[i]);
      at.e2[i] = std::erf(k * at.d2[i]);
      const double r = q(5) + q(6) * at.e1[i] * at.e2[i] - values[std::size_t(i)];
      at.cost += r * r;
    }
  };
  AtPixels current, trial;
  evaluate(p, current);
  // The start's mean and amplitude: linear given the rest.
  {
    Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
    Eigen::Vector2d aty = Eigen::Vector2d::Zero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d row(1.0, current.e1[i] * current.e2[i]);
      ata += row * row.transpose();
      aty += row * values[std::size_t(i)];
    }
    if (std::abs(ata.determinant()) < 1e-9) return fit;
    p.tail<2>() = ata.ldlt().solve(aty);
    evaluate(p, current);
  }
  const double two_over_root_pi = 2.0 / std::sqrt(kPi);
  // The Jacobian's rows and the residuals, kept between calls: J^T J in one product.
  Eigen::Matrix<double, Eigen::Dynamic, 7> jacobian(n, 7);
  Eigen::VectorXd residuals(n);
  const auto normal_equations = [&](const Params& q, const AtPixels& at, Eigen::Matrix<double, 7, 7>& h, Params& g) {
    const Eigen::Vector2d n1(std::cos(q(2)), std::sin(q(2))), n2(std::cos(q(3)), std::sin(q(3)));
    const double k = 1.0 / (std::sqrt(2.0) * q(4));
    for (int i = 0; i < n; ++i) {
      const double d1 = at.d1[i], d2 = at.d2[i], e1 = at.e1[i], e2 = at.e2[i];
      const Eigen::Vector2d x = xs[std::size_t(i)] - q.head<2>();
      // d erf(k d) / d d and / d s.
      const double g1 = two_over_root_pi * k * std::exp(-k * k * d1 * d1);
      const double g2 = two_over_root_pi * k * std::exp(-k * k * d2 * d2);
      auto j = jacobian.row(i);
      j.head<2>() = -q(6) * (g1 * e2 * n1 + g2 * e1 * n2).transpose();
      j(2) = q(6) * g1 * e2 * (-n1.y() * x.x() + n1.x() * x.y());
      j(3) = q(6) * g2 * e1 * (-n2.y() * x.x() + n2.x() * x.y());
      j(4) = -q(6) * (g1 * d1 * e2 + g2 * d2 * e1) / q(4);
      j(5) = 1.0;
      j(6) = e1 * e2;
      residuals[i] = q(5) + q(6) * e1 * e2 - values[std::size_t(i)];
    }
    h.noalias() = jacobian.transpose() * jacobian;
    g.noalias() = jacobian.transpose() * residuals;
  };
  // Levenberg-Marquardt from the start.
  double lambda = 1e-3;
  Eigen::Matrix<double, 7, 7> h;
  Params g;
  for (int iteration = 0; iteration < 50 && !fit.converged; ++iteration) {
    normal_equations(p, current, h, g);
    bool improved = false;
    for (int attempt = 0; attempt < 12 && !improved; ++attempt) {
      Eigen::Matrix<double, 7, 7> damped = h;
      damped.diagonal() *= 1.0 + lambda;
      const Params step = -damped.ldlt().solve(g);
      const Params q = p + step;
      if (!(q(4) > 0.05)) {
        lambda *= 10;
        continue;
      }
      evaluate(q, trial);
      if (trial.cost <= current.cost) {
        improved = true;
        fit.converged = step.head<2>().norm() < 1e-5 && current.cost - trial.cost <= 1e-10 * current.cost + 1e-12;
        p = q;
        std::swap(current, trial);
        lambda = std::max(lambda * 0.3, 1e-9);
      } else {
        lambda *= 10;
      }
    }
    if (!improved) fit.converged = lambda > 1e6;  // at the minimum to the cost's precision
  }
  // A corner that wandered from the start, an edge wider than the window or without contrast
  // is not this model's to locate.
  if (!fit.converged || (p.head<2>() - start).norm() > 0.5 || p(4) > half_window || std::abs(p(6)) < 5.0) {
    fit.converged = false;
    return fit;
  }
  normal_equations(p, current, h, g);
  const Eigen::Matrix<double, 7, 7> inverse = h.ldlt().solve(Eigen::Matrix<double, 7, 7>::Identity());
  fit.pixel = p.head<2>();
  fit.covariance = inverse.topLeftCorner<2, 2>();
  fit.blur_px = p(4);
  return fit;
}

namespace {

/// The image in grey.
cv::Mat grey_of(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

/// `grey` scaled to at most 960 px, the detectors' input (`scale`: the factor, at most 1).
cv::Mat reduced(const cv::Mat& grey, double& scale) {
  scale = std::min(1.0, 960.0 / double(std::max(grey.cols, grey.rows)));
  cv::Mat small = grey;
  if (scale < 1.0) cv::resize(grey, small, cv::Size(), scale, scale, cv::INTER_AREA);
  return small;
}

}  // namespace

BoardDetection detect_board(const cv::Mat& image, int cols, int rows) {
  const cv::Mat grey = grey_of(image);
  // Both detectors search the image scaled to at most 960 px, and the corners are refined at
  // full resolution below. The classic detector's search grows with the pixels, and without
  // bound when the board in view is not the size asked for (or only part of it is in view):
  // 47 s on a full-HD frame at full size, 1 s at 960 px; where it finds the board, the corners
  // refined from either start agree to 1e-4 px.
  double scale = 1.0;
  const cv::Mat small = reduced(grey, scale);
  const cv::Size pattern(cols, rows);
  BoardDetection detection;
  std::vector<cv::Point2f> corners;
  if (cv::findChessboardCorners(small, pattern, corners,
                                cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK)) {
    detection.detector = "findChessboardCorners";
  } else {
    // The sector-based detector finds boards the classic one misses (small squares, blur, a
    // board near the border), for 0.2 s on a frame without a board (a second more with its
    // ACCURACY flag, which the refinement below makes needless).
    if (!cv::findChessboardCornersSB(small, pattern, corners, 0)) {
      detection.reason = "no board found (or only part of it in view)";
      return detection;
    }
    detection.detector = "findChessboardCornersSB";
  }
  for (cv::Point2f& p : corners) p = (p + cv::Point2f(0.5f, 0.5f)) / float(scale) - cv::Point2f(0.5f, 0.5f);
  for (const cv::Point2f& p : corners) detection.pixels.emplace_back(p.x, p.y);
  // The refinement window: a quarter of the corner spacing each side, so it never reaches the
  // next corner; it must fit inside the image.
  const double spacing = corner_spacing_px(detection.pixels, cols, rows);
  const int half = std::clamp(int(spacing / 4), 2, 10);
  for (const Eigen::Vector2d& p : detection.pixels) {
    if (p.x() < half + 1 || p.y() < half + 1 || p.x() > grey.cols - half - 2 || p.y() > grey.rows - half - 2) {
      detection.pixels.clear();
      detection.detector.clear();
      detection.reason = "the board is cut off at the image border";
      return detection;
    }
  }
  cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  for (std::size_t i = 0; i < corners.size(); ++i) detection.pixels[i] = Eigen::Vector2d(corners[i].x, corners[i].y);
  // Then each corner by the model of its window (fit_corner), started from cornerSubPix's and
  // the edges' directions to its neighbours; where the model does not fit, cornerSubPix's.
  const std::vector<Eigen::Vector2d> started = detection.pixels;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = std::size_t(r * cols + c);
      const Eigen::Vector2d along = c + 1 < cols ? started[i + 1] - started[i] : started[i] - started[i - 1];
      const Eigen::Vector2d down = r + 1 < rows ? started[i + std::size_t(cols)] - started[i]
                                                : started[i] - started[i - std::size_t(cols)];
      const CornerFit fit = fit_corner(grey, started[i], along, down, half);
      if (fit.converged) {
        detection.pixels[i] = fit.pixel;
        detection.covariances.push_back(fit.covariance);
      } else {
        detection.covariances.push_back(corner_covariance(grey, started[i], half));
        ++detection.classic_corners;
      }
    }
  }
  detection.image_noise = board_image_noise(grey, detection.pixels, cols, rows);
  detection.found = true;
  return detection;
}

std::optional<std::pair<int, int>> board_in_view(const cv::Mat& image) {
  if (image.empty()) return std::nullopt;
  double scale = 1.0;
  const cv::Mat small = reduced(grey_of(image), scale);
  std::vector<cv::Point2f> corners;
  cv::Mat meta;
  if (!cv::findChessboardCornersSB(small, cv::Size(3, 3), corners, cv::CALIB_CB_LARGER, meta) || meta.empty()) {
    return std::nullopt;
  }
  return std::pair{meta.cols, meta.rows};
}

std::string board_size_advice(const cv::Mat& image, int cols, int rows) {
  const std::string asked = std::to_string(cols) + " x " + std::to_string(rows);
  std::optional<std::pair<int, int>> seen = board_in_view(image);
  if (seen && *seen != std::pair{cols, rows} && *seen != std::pair{rows, cols}) {
    // Which side is across depends on how the board is turned: told the way rig.yaml's is.
    if ((seen->first > seen->second) != (cols > rows)) std::swap(seen->first, seen->second);
    return "the image shows a board of " + std::to_string(seen->first) + " x " + std::to_string(seen->second) +
           " inner corners, and rig.yaml's board is " + asked + ": if that is the whole board, set board.cols: " +
           std::to_string(seen->first) + " and board.rows: " + std::to_string(seen->second) +
           " (the corners where four squares meet, across and down)";
  }
  return "if it does, rig.yaml's board size (" + asked +
         " inner corners) may not be the board's: count the corners where four squares meet, across and down";
}

}  // namespace pantilt::vision
