/// @file units.hpp
/// Angle units for the edges of the library (the library itself works in radians).
#pragma once

namespace pantilt {

inline constexpr double kPi = 3.14159265358979323846;

constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace pantilt
