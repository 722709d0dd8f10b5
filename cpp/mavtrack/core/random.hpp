// Counter-based random numbers: the value for (seed, stream, index) does not depend on the order
// in which values are drawn, so simulated recordings are reproducible and can be generated in
// parallel.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace mavtrack {

constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Uniform in [0, 1) for draw `k` of point `index` in stream `seed`.
inline double uniform01(std::uint64_t seed, std::uint64_t index, std::uint64_t k) {
  const std::uint64_t h = splitmix64(splitmix64(seed ^ (index * 0xd1b54a32d192ed03ULL)) + k);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

/// Standard normal (Box-Muller) for draw `k` of point `index`.
inline double normal01(std::uint64_t seed, std::uint64_t index, std::uint64_t k) {
  const double u1 = 1.0 - uniform01(seed, index, 2 * k), u2 = uniform01(seed, index, 2 * k + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

/// Two independent standard normals (both outputs of one Box-Muller draw `k`).
inline Eigen::Vector2d normal_pair(std::uint64_t seed, std::uint64_t index, std::uint64_t k) {
  const double u1 = 1.0 - uniform01(seed, index, 2 * k), u2 = uniform01(seed, index, 2 * k + 1);
  const double r = std::sqrt(-2.0 * std::log(u1)), a = 2.0 * std::numbers::pi * u2;
  return {r * std::cos(a), r * std::sin(a)};
}

}  // namespace mavtrack
