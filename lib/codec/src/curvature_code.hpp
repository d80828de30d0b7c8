// The signed-log curvature code shared by dpq and the Draco baseline:
// linear below a floor (k_linear_codes units per floor), logarithmic above
// it (ratio k_curvature_ratio a unit), so every curvature is coded with a
// relative error below 1/128 above the floor and an absolute one below it.
// dpq codes whole units (curvature_code, curvature_from_code, bit-exact on
// every machine: tables, no pow); Draco quantizes the continuous value
// (log_curvature, curvature_of_log).
#pragma once

#include <cstdint>

namespace dp::detail {

// Curvature codes: |c| <= k_linear_codes is linear (c * floor / 64), above it
// floor * ratio^(|c| - 64) with ratio = 65/64, exact in binary.
inline constexpr std::int32_t k_linear_codes = 64;
inline constexpr double k_curvature_ratio = 65.0 / 64.0;
inline constexpr std::int32_t k_max_curvature_code = 1 << 16;

// The curvature of a whole code (|code| <= k_max_curvature_code); floor > 0.
double curvature_from_code(std::int32_t code, double floor);
// The code whose decoded value is nearest to k (encoder only).
std::int32_t curvature_code(double k, double floor);

// The same code as a continuous value, and back (the Draco baseline).
double log_curvature(double k, double floor);
double curvature_of_log(double c, double floor);

} // namespace dp::detail
