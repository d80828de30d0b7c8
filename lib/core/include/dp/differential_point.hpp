// The differential point (Kalaiah & Varshney 2001): a surface sample with its
// local frame, principal curvatures, rectangle half-widths and colours.
#pragma once

#include <glm/vec3.hpp>

#include <cmath>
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
  // Edge clip (clip_code below): per side of the rectangle, how much of the
  // half-width is cut away where the surface ends or creases. All zero (no
  // clip) for almost every DP. `reserved` is the name of these bytes before
  // they had a use, kept so code written against it still compiles.
  union {
    std::uint8_t clip[2] = {0, 0};
    std::uint8_t reserved[2];
  };
};
static_assert(std::is_standard_layout_v<DifferentialPoint>);
static_assert(sizeof(DifferentialPoint) == 72);

// The four sides of a DP's rectangle, in its tangent frame.
enum class RectSide : int { plus_u = 0, minus_u = 1, plus_v = 2, minus_v = 3 };

// Edge clip codes: side s keeps lambda * (1 - code / k_clip_steps) of its
// half-width (lambda_u for the u sides, lambda_v for the v sides), code in
// 0..k_clip_steps; 0 keeps the whole side, k_clip_steps cuts it to the centre.
// Stored as a fraction, not a length, so a decoder that recomputes the
// widths from epsilon and delta recomputes the clipped extents with them.
// Packed four bits a side: clip[0] = plus_u | minus_u << 4, clip[1] = plus_v | minus_v << 4.
inline constexpr int k_clip_steps = 15;
inline int clip_code(const DifferentialPoint& dp, RectSide s) {
  const int i = int(s);
  return (dp.clip[i >> 1] >> ((i & 1) * 4)) & 0xf;
}
// code is clamped to 0..k_clip_steps.
inline void set_clip_code(DifferentialPoint& dp, RectSide s, int code) {
  const int i = int(s), shift = (i & 1) * 4;
  code = code < 0 ? 0 : code > k_clip_steps ? k_clip_steps : code;
  dp.clip[i >> 1] = std::uint8_t((dp.clip[i >> 1] & ~(0xf << shift)) | (code << shift));
}
inline bool is_clipped(const DifferentialPoint& dp) { return (dp.clip[0] | dp.clip[1]) != 0; }
// The extent of side s from the centre, model units, >= 0.
inline float clip_extent(const DifferentialPoint& dp, RectSide s) {
  const float lambda = (int(s) < 2) ? dp.lambda_u : dp.lambda_v;
  return lambda * float(k_clip_steps - clip_code(dp, s)) / float(k_clip_steps);
}
// The smallest code whose extent (clip_extent) reaches at least `extent`
// model units; 0 when extent >= lambda (nothing to clip).
int clip_code_for(float extent, float lambda);

// The paper's raw DP: 6 colour bytes + 14 float32 (position, u, v, normal, k_u, k_v).
// Every storage figure is quoted against this.
inline constexpr std::size_t k_raw_dp_bytes = 62;

// Principal half-widths of a DP's rectangle (docs/dp-method.md, section 4):
// lambda = min(delta, a / |k|) with a = sqrt(2 epsilon - epsilon^2), computed
// without dividing by a vanishing curvature. epsilon in (0, 1], delta > 0, in
// model units. Deterministic: the same inputs give bit-identical results, so
// decoders recompute widths instead of storing them.
float half_width(float curvature, double epsilon, double delta);

// half_width at one (epsilon, delta) for many curvatures, with a computed
// once: HalfWidths(epsilon, delta)(k) == half_width(k, epsilon, delta) bit for bit.
struct HalfWidths {
  HalfWidths(double epsilon, double delta);
  float operator()(float curvature) const {
    const double k = std::fabs(double(curvature));
    return float(k * delta <= a ? delta : a / k);
  }
  double a, delta;
};

// The shading normal of a DP at tangent-plane coordinates (u, v), model
// units, in world directions (its frame): docs/dp-method.md section 5's
// normal model n = e_z - A(kappa_p(t) d) (k_u u e_x + k_v v e_y), unit, the
// analytic form of what the renderer's normal maps hold (its shader: a DP
// turning by under a microradian across its rectangle is flat, normal e_z;
// rho = k_v / k_u clamped to [-1, 1]). Any finite (u, v), inside the
// rectangle or not.
glm::vec3 model_normal(const DifferentialPoint& dp, float u, float v);

// A(x) = arcsin(x) / x, x clamped to the arcsin domain [-1, 1] (series near 0;
// dp-method.md section 12).
double arcsin_ratio(double x);

// The same model in map coordinates: U = k_u u, V = k_u v, rho = k_v / k_u,
// in the DP's local frame (x along dir_u, z the normal); (0, 0, 1) at U = V = 0.
glm::dvec3 map_normal(double U, double V, double rho);

// True when every float of the DP is finite.
bool is_finite(const DifferentialPoint& dp);

// Bitwise equality of every field (NaN-safe, distinguishes -0 and +0).
bool bitwise_equal(const DifferentialPoint& a, const DifferentialPoint& b);

} // namespace dp
