/// @file aim_residual.hpp
/// The aim's equations at a pose: the ray point s d carried through the model, the residual
/// f = A_pan A_tilt (s d) - t and its analytic Jacobian, and the optical centre (aim.hpp).
#pragma once

#include <Eigen/Core>

#include "pantilt/core/detail/turn.hpp"
#include "pantilt/core/pan_tilt_model.hpp"

namespace pantilt::aim_detail {

using Eigen::Matrix3d;
using Eigen::Vector3d;

/// The residual f = A_pan A_tilt (s d) - t and its Jacobian J = [df/dpan, df/dtilt, df/ds]:
///   u = A_tilt(tilt)(s d),  w = A_pan(pan) u,
///   df/dpan = n_pan x (w - p_pan),  df/dtilt = R_pan (n_tilt x (u - p_tilt)),
///   df/ds = R_pan R_tilt d.
struct Evaluation {
  Vector3d residual;
  Matrix3d jacobian;
};

/// The intermediate points u (after the tilt) and w (after the pan) of the ray point s d.
struct RayPoint {
  Vector3d u;
  Vector3d w;
};

inline RayPoint ray_point(const PanTiltModel& model, const Vector3d& ray, const Turn& pan_turn,
                          const Turn& tilt_turn, double s) {
  const RotationAxis& pan = model.pan_axis;
  const RotationAxis& tilt = model.tilt_axis;
  // Rodrigues on vectors: a few turned vectors cost less than two rotation matrices.
  const Vector3d u = tilt.point() + tilt.turn_vector(s * ray - tilt.point(), tilt_turn.cos, tilt_turn.sin);
  return {u, pan.point() + pan.turn_vector(u - pan.point(), pan_turn.cos, pan_turn.sin)};
}

/// The ray's direction in the world at a pose: R_pan R_tilt d.
inline Vector3d ray_direction(const PanTiltModel& model, const Vector3d& ray, const Turn& pan_turn,
                              const Turn& tilt_turn) {
  return model.pan_axis.turn_vector(model.tilt_axis.turn_vector(ray, tilt_turn.cos, tilt_turn.sin),
                                    pan_turn.cos, pan_turn.sin);
}

inline Matrix3d jacobian_at(const PanTiltModel& model, const Vector3d& ray, const Turn& pan_turn,
                            const Turn& tilt_turn, const RayPoint& point) {
  const RotationAxis& pan = model.pan_axis;
  const RotationAxis& tilt = model.tilt_axis;
  Matrix3d jacobian;
  jacobian.col(0) = pan.derivative_of_turned_point(point.w);
  jacobian.col(1) = pan.turn_vector(tilt.derivative_of_turned_point(point.u), pan_turn.cos, pan_turn.sin);
  jacobian.col(2) = ray_direction(model, ray, pan_turn, tilt_turn);
  return jacobian;
}

inline Evaluation evaluate(const PanTiltModel& model, const Vector3d& ray, const Vector3d& target,
                           const Turn& pan_turn, const Turn& tilt_turn, double s) {
  const RayPoint point = ray_point(model, ray, pan_turn, tilt_turn, s);
  return {point.w - target, jacobian_at(model, ray, pan_turn, tilt_turn, point)};
}

/// The same at theta = (pan, tilt, s).
inline Evaluation evaluate(const PanTiltModel& model, const Vector3d& ray, const Vector3d& target,
                           const Vector3d& theta) {
  return evaluate(model, ray, target, Turn::of(theta[0]), Turn::of(theta[1]), theta[2]);
}

/// A point of Newton's search: the two turns and the range s along the ray.
struct AimState {
  Turn pan;
  Turn tilt;
  double s = 0.0;
};

/// The camera's optical centre in the world at a pose: A_pan A_tilt 0.
inline Vector3d optical_centre(const PanTiltModel& model, const Turn& pan, const Turn& tilt) {
  const RotationAxis& pan_axis = model.pan_axis;
  const RotationAxis& tilt_axis = model.tilt_axis;
  const Vector3d u = tilt_axis.point() - tilt_axis.turn_vector(tilt_axis.point(), tilt.cos, tilt.sin);
  return pan_axis.point() + pan_axis.turn_vector(u - pan_axis.point(), pan.cos, pan.sin);
}

}  // namespace pantilt::aim_detail
