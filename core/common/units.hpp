#pragma once
// SI inside, degrees only at the user-facing edge: these are the only conversions the code uses.
#include <numbers>

namespace rrf {

inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;

constexpr double degToRad(double deg) noexcept { return deg * kRadPerDeg; }
constexpr double radToDeg(double rad) noexcept { return rad * kDegPerRad; }

}  // namespace rrf
