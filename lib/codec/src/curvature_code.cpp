// Built with -ffp-contract=off (lib/codec/CMakeLists.txt), like codec_dpq.cpp:
// dpq's encoder and decoder must get bit-identical curvatures.
#include "curvature_code.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

namespace dp::detail {
namespace {

// ratio^e = high[e / 256] * low[e % 256], both tables by repeated
// multiplication (relative error below 1e-13, against the 1/128 bound): two
// table reads per curvature instead of a power per decoded DP.
struct CurvaturePowers {
  std::array<double, 256> low, high;
};

const CurvaturePowers& curvature_powers() {
  static const CurvaturePowers powers = [] {
    CurvaturePowers p;
    p.low[0] = p.high[0] = 1.0;
    for (std::size_t j = 1; j < 256; ++j) p.low[j] = p.low[j - 1] * k_curvature_ratio;
    const double step = p.low[255] * k_curvature_ratio;
    for (std::size_t j = 1; j < 256; ++j) p.high[j] = p.high[j - 1] * step; // inf past the double range
    return p;
  }();
  return powers;
}

} // namespace

double curvature_from_code(std::int32_t code, double floor) {
  static_assert(k_max_curvature_code - k_linear_codes < 256 * 256);
  const std::int32_t mag = code < 0 ? -code : code;
  double k;
  if (mag <= k_linear_codes) {
    k = double(mag) * floor / double(k_linear_codes);
  } else {
    const CurvaturePowers& p = curvature_powers();
    const std::size_t e = std::size_t(mag - k_linear_codes);
    k = floor * (p.high[e >> 8] * p.low[e & 255]);
  }
  return code < 0 ? -k : k;
}

std::int32_t curvature_code(double k, double floor) {
  const double mag = std::fabs(k);
  std::int32_t guess;
  if (mag <= floor) {
    guess = std::int32_t(std::lround(mag / floor * k_linear_codes));
  } else {
    const double e = std::log(mag / floor) / std::log(k_curvature_ratio);
    guess = k_linear_codes + std::int32_t(std::min(e, double(k_max_curvature_code)));
  }
  std::int32_t best = 0;
  double best_err = std::numeric_limits<double>::infinity();
  for (std::int32_t c = std::max(0, guess - 2); c <= std::min(k_max_curvature_code, guess + 2); ++c) {
    const double err = std::fabs(float(curvature_from_code(c, floor)) - mag);
    if (err < best_err) best_err = err, best = c;
  }
  return k < 0 ? -best : best;
}

double log_curvature(double k, double floor) {
  const double m = std::fabs(k);
  const double c = m <= floor ? k_linear_codes * m / floor
                              : k_linear_codes + std::log(m / floor) / std::log(k_curvature_ratio);
  return k < 0 ? -c : c;
}

double curvature_of_log(double c, double floor) {
  const double m = std::fabs(c);
  const double k = m <= k_linear_codes ? m * floor / k_linear_codes
                                       : floor * std::exp((m - k_linear_codes) * std::log(k_curvature_ratio));
  return c < 0 ? -k : k;
}

} // namespace dp::detail
