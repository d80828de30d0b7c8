// The differential point (Kalaiah & Varshney 2001): a surface sample with its
// local frame, principal curvatures, rectangle half-widths and colours.
#pragma once

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace dp {

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

// In-memory layout, also the renderer's per-instance layout (72 bytes).
// Invariants: all values finite; normal, dir_u, dir_v unit and orthonormal
// with dir_u x dir_v = normal; |k_u| >= |k_v|; lambda_* = half_width(k_*, epsilon, delta).
struct DifferentialPoint {
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f, 0.0f, 1.0f};
  glm::vec3 dir_u{1.0f, 0.0f, 0.0f};
  glm::vec3 dir_v{0.0f, 1.0f, 0.0f};
  float k_u = 0.0f, k_v = 0.0f;           // 1 / model units
  float lambda_u = 0.0f, lambda_v = 0.0f; // model units
  Rgb8 diffuse, specular;
  std::uint8_t reserved[2] = {0, 0};
};
static_assert(std::is_standard_layout_v<DifferentialPoint>);
static_assert(sizeof(DifferentialPoint) == 72);

// The paper's raw DP: 6 colour bytes + 14 float32 (position, u, v, normal, k_u, k_v).
// Every storage figure is quoted against this.
inline constexpr std::size_t k_raw_dp_bytes = 62;

// Principal half-widths of a DP's rectangle (docs/dp-method.md, section 4):
// lambda = min(delta, a / |k|) with a = sqrt(2 epsilon - epsilon^2), computed
// without dividing by a vanishing curvature. epsilon in (0, 1], delta > 0, in
// model units. Deterministic: the same inputs give bit-identical results, so
// decoders recompute widths instead of storing them.
float half_width(float curvature, double epsilon, double delta);

// True when every float of the DP is finite.
bool is_finite(const DifferentialPoint& dp);

// Bitwise equality of every field (NaN-safe, distinguishes -0 and +0).
bool bitwise_equal(const DifferentialPoint& a, const DifferentialPoint& b);

} // namespace dp
