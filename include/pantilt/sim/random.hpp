/// @file random.hpp
/// Random numbers that are the same for a seed on every platform: straight from
/// std::mt19937_64 (whose output the standard fixes), never through a std distribution
/// (whose algorithms are left to each standard library).
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace pantilt::sim {

using Rng = std::mt19937_64;

/// Uniform in [low, high) from the top 53 bits of one engine draw.
inline double uniform(Rng& rng, double low, double high) {
  return low + (high - low) * double(rng() >> 11) * 0x1.0p-53;
}

/// Normal with mean 0 and standard deviation `sigma` (Box-Muller, one value per call).
inline double normal(Rng& rng, double sigma) {
  if (sigma == 0.0) return 0.0;
  const double u1 = 1.0 - uniform(rng, 0.0, 1.0);  // in (0, 1]
  const double u2 = uniform(rng, 0.0, 1.0);
  return sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

/// An independent stream for one part of a simulation (e.g. frame k's image noise), so that
/// parts can be made in any order or in parallel with the same result.
inline Rng stream(std::uint64_t seed, std::uint64_t part, std::uint64_t index = 0) {
  std::seed_seq sequence{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(part),
                         std::uint32_t(index), std::uint32_t(index >> 32)};
  return Rng(sequence);
}

}  // namespace pantilt::sim
