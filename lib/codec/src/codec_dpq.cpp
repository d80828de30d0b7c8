// The dpq codec (see codec_dpq.hpp for the format and its error bounds).
// Built with -ffp-contract=off (lib/codec/CMakeLists.txt): the prediction code
// below must round identically in encoder and decoder.
#include "curvature_code.hpp"
#include "plane_coder.hpp"
#include "point_order.hpp"
#include "range_coder.hpp"

#include <dp/differential_point.hpp>
#include <dp/bytes.hpp>
#include <dp/codec_dpq.hpp>
#include <dp/compare.hpp>
#include <dp/store.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <string>

namespace dp {
namespace {

using glm::dvec3;
using detail::curvature_code;
using detail::curvature_from_code;
using detail::k_max_curvature_code;

constexpr std::size_t k_fixed_header_bytes = 4 + 4 + 4 + 12 + 24 + 2;
constexpr std::int32_t k_max_residual = (1 << 30) - 1;
constexpr std::size_t k_max_palette = 65535;
constexpr double k_pi = 3.14159265358979323846;

// The finer frame grid of DPs flagged in s_rot_fine, in units of frame_step.
constexpr double k_fine_frame_step = 0.25;

// Residual streams, one adaptive model each.
enum Stream : int {
  s_pos_x, s_pos_y, s_pos_z, s_rot_turn, s_rot_fine, s_rot_index, s_rot_a, s_rot_b, s_rot_c, s_k_u, s_k_v, s_colour,
  k_stream_count
};

dvec3 to_d(const glm::vec3& v) { return dvec3(double(v.x), double(v.y), double(v.z)); }

// The rotation taking unit a to unit b (about a x b), applied to x.
dvec3 rotate_between(const dvec3& a, const dvec3& b, const dvec3& x) {
  const double c = glm::dot(a, b);
  if (!(1.0 + c > 1e-12)) return x; // antiparallel: no unique minimal rotation
  const dvec3 w = glm::cross(a, b);
  return x * c + glm::cross(w, x) + w * (glm::dot(w, x) / (1.0 + c));
}

dvec3 normalized(const dvec3& v) { return v / std::sqrt(glm::dot(v, v)); }

// A decoded DP as the predictor sees it: the output floats, widened.
struct Frame {
  dvec3 u, v, n;
};

Frame frame_of(const DifferentialPoint& dp) { return {to_d(dp.dir_u), to_d(dp.dir_v), to_d(dp.normal)}; }

// Per-chunk predictor choices (payload header byte `predictor`). They only
// matter where a DP has a row above it (stride > 0); where a predictor lacks
// a tap (the first rows and columns, the last ones) the next simpler one is used.
constexpr std::uint8_t k_step_mask = 0x03; // tangent step: 0 the predecessor's carried along the row,
constexpr std::uint8_t k_step_central = 1; //   1 the central difference above (up-right - up-left) / 2,
                                           //     else the step above (up - up-left),
constexpr std::uint8_t k_step_wide = 2;    //   2 k_wide_weights over the positions, else 1
constexpr std::uint8_t k_curv_wide = 4;    // curvature codes: the predecessor's, or with this bit
                                           //   k_wide_weights over the codes, else
                                           //   left + (up-right - up-left) / 2, else left + up - up-left
constexpr std::uint8_t k_predictor_mask = 0x07;

// The decoded DPs that predict DP i. With a row stride the coding order is a
// grid, row after row: a DP's row above is i - stride, and a row start is
// predicted down its column instead of from the end of the previous row.
struct Neighbours {
  std::int64_t a = -1, b = -1;          // predecessor and the one before it (along a row, or a column)
  std::int64_t u = -1, ul = -1, ur = -1; // up, up-left, up-right
  std::array<std::int64_t, 8> wide{};    // the k_wide_weights taps; wide[0] < 0 when any is missing
};

// Every decoded value carries its own rounding error, and a prediction sums
// its taps' errors weighted by the squared weights. The linear-precise
// predictor of least weight norm over these 8 causal grid neighbours (offsets
// (column, row): l(-1,0) ul(-1,-1) u(0,-1) ur(1,-1) ll(-2,0) uu(0,-2)
// ull(-2,-1) urr(2,-1)) has norm 0.51, against 1.5 for l + (ur - ul) / 2: on
// a dense grid, where the surface is nearly linear between neighbours, that
// is most of what is left of the residuals.
constexpr std::array<std::int64_t, 8> k_wide_weights{36, 1, 10, 19, 27, -25, -8, 28};
constexpr std::int64_t k_wide_denominator = 88;

Neighbours neighbours_of(std::size_t i, std::size_t stride) {
  Neighbours nb;
  const auto at = [](std::size_t k) { return std::int64_t(k); };
  if (i == 0) return nb;
  if (stride == 0 || i < stride) {
    nb.a = at(i - 1), nb.b = i >= 2 ? at(i - 2) : -1;
    return nb;
  }
  const std::size_t col = i % stride;
  if (col == 0) {
    nb.a = at(i - stride), nb.b = i >= 2 * stride ? at(i - 2 * stride) : -1;
    return nb;
  }
  nb.a = at(i - 1), nb.b = col >= 2 ? at(i - 2) : -1;
  nb.u = at(i - stride), nb.ul = at(i - stride - 1), nb.ur = col + 1 < stride ? at(i - stride + 1) : -1;
  nb.wide[0] = -1;
  if (col >= 2 && col + 2 < stride && i >= 2 * stride)
    nb.wide = {nb.a, nb.ul, nb.u, nb.ur, nb.b, at(i - 2 * stride), at(i - stride - 2), at(i - stride + 2)};
  return nb;
}

// What encoder and decoder know when they reach DP i: the DPs decoded so far
// and their curvature codes.
struct Decoded {
  std::span<const DifferentialPoint> dps;
  std::span<const std::int32_t> cu, cv;
  std::size_t stride = 0;
  std::uint8_t predictor = 0;
  dvec3 origin; // position of the first DP
};

// What the decoder predicts for DP i from the DPs before it.
struct Prediction {
  dvec3 origin;    // predecessor's position (or the chunk origin)
  Frame frame;     // predecessor's frame (the axes of the position residual)
  double k_u = 0, k_v = 0;
  double step_x = 0, step_y = 0; // predicted tangent step in `frame`
  std::int32_t cu = 0, cv = 0;   // predicted curvature codes
  Neighbours nb;
};

// sum / denominator rounded half away from zero, within the code range.
std::int32_t rounded_code(std::int64_t sum, std::int64_t denominator) {
  const std::int64_t q = sum >= 0 ? (sum + denominator / 2) / denominator : -((denominator / 2 - sum) / denominator);
  return std::int32_t(std::clamp<std::int64_t>(q, -k_max_curvature_code, k_max_curvature_code));
}

Prediction predict(const Decoded& d, std::size_t i) {
  Prediction p;
  p.nb = neighbours_of(i, d.stride);
  if (p.nb.a < 0) {
    p.origin = d.origin;
    p.frame = {dvec3(1, 0, 0), dvec3(0, 1, 0), dvec3(0, 0, 1)};
    return p;
  }
  const DifferentialPoint& a = d.dps[std::size_t(p.nb.a)];
  p.origin = to_d(a.position);
  p.frame = frame_of(a);
  p.k_u = double(a.k_u);
  p.k_v = double(a.k_v);
  const auto tangent_step = [&](const dvec3& from_normal, const dvec3& step) {
    const dvec3 s = rotate_between(from_normal, p.frame.n, step);
    p.step_x = glm::dot(s, p.frame.u);
    p.step_y = glm::dot(s, p.frame.v);
  };
  const bool above = p.nb.u >= 0;
  const std::uint8_t step_mode = above ? d.predictor & k_step_mask : 0;
  const bool wide = p.nb.wide[0] >= 0;
  if (step_mode == k_step_wide && wide) { // no transport between normals: chosen where the taps are close
    dvec3 sum(0.0);
    for (std::size_t k = 0; k < 8; ++k)
      sum += (to_d(d.dps[std::size_t(p.nb.wide[k])].position) - p.origin) * double(k_wide_weights[k]);
    const dvec3 s = sum / double(k_wide_denominator);
    p.step_x = glm::dot(s, p.frame.u);
    p.step_y = glm::dot(s, p.frame.v);
  } else if (step_mode != 0 && p.nb.ur >= 0) {
    const DifferentialPoint &ul = d.dps[std::size_t(p.nb.ul)], &ur = d.dps[std::size_t(p.nb.ur)];
    tangent_step(to_d(d.dps[std::size_t(p.nb.u)].normal), (to_d(ur.position) - to_d(ul.position)) * 0.5);
  } else if (step_mode != 0) {
    const DifferentialPoint &u = d.dps[std::size_t(p.nb.u)], &ul = d.dps[std::size_t(p.nb.ul)];
    tangent_step(to_d(ul.normal), to_d(u.position) - to_d(ul.position));
  } else if (p.nb.b >= 0) {
    const DifferentialPoint& b = d.dps[std::size_t(p.nb.b)];
    tangent_step(to_d(b.normal), p.origin - to_d(b.position));
  }
  const std::size_t ia = std::size_t(p.nb.a);
  p.cu = d.cu[ia], p.cv = d.cv[ia];
  const bool curv_above = above && (d.predictor & k_curv_wide) != 0;
  if (curv_above && wide) {
    std::int64_t su = 0, sv = 0;
    for (std::size_t k = 0; k < 8; ++k) {
      su += k_wide_weights[k] * d.cu[std::size_t(p.nb.wide[k])];
      sv += k_wide_weights[k] * d.cv[std::size_t(p.nb.wide[k])];
    }
    p.cu = rounded_code(su, k_wide_denominator), p.cv = rounded_code(sv, k_wide_denominator);
  } else if (curv_above && p.nb.ur >= 0) {
    const std::size_t l = std::size_t(p.nb.ul), r = std::size_t(p.nb.ur);
    p.cu = rounded_code(2 * std::int64_t(p.cu) + d.cu[r] - d.cu[l], 2);
    p.cv = rounded_code(2 * std::int64_t(p.cv) + d.cv[r] - d.cv[l], 2);
  } else if (curv_above) {
    const std::size_t u = std::size_t(p.nb.u), l = std::size_t(p.nb.ul);
    p.cu = rounded_code(std::int64_t(p.cu) + d.cu[u] - d.cu[l], 1);
    p.cv = rounded_code(std::int64_t(p.cv) + d.cv[u] - d.cv[l], 1);
  }
  return p;
}

double predicted_height(const Prediction& p, double x, double y) { return 0.5 * (p.k_u * x * x + p.k_v * y * y); }

// How predicted and decoded frames are rounded: payload format 3 (written)
// writes the tilt out for an orthonormal frame and renormalises by a Newton
// step; format 2 (read) normalised with a square root and rotated with
// rotate_between. Both are exact up to rounding, but encoder and decoder must
// round alike, so a reader follows the payload's format.
enum class FrameRounding { exact, newton };
constexpr FrameRounding k_written_rounding = FrameRounding::newton; // k_dpq_format's

// The frame predicted at tangent offset (x, y) from frame f with principal
// curvatures k_u, k_v: f rotated with the normal its shape operator predicts
// there, n' = (n - a u - b v) / s with a = k_u x, b = k_v y, s = sqrt(1 + a^2 + b^2).
// Format 3 writes the minimal rotation n -> n' (about w = (b u - a v) / s) out
// for an orthonormal f: one square root and one division (format 2's
// rotate_between costs a division per axis and a normalisation).
Frame tilted_frame(const Frame& f, double k_u, double k_v, double x, double y, FrameRounding rounding) {
  const double a = k_u * x, b = k_v * y;
  if (rounding == FrameRounding::exact) {
    const dvec3 n = normalized(f.n - (f.u * a + f.v * b));
    return {rotate_between(f.n, n, f.u), rotate_between(f.n, n, f.v), n};
  }
  const double s = std::sqrt(1.0 + a * a + b * b);
  const double g = 1.0 / (s * (s + 1.0)); // 1 / (s^2 (1 + 1/s))
  const double inv = g * (s + 1.0);       // 1 / s
  const dvec3 w = f.u * b - f.v * a;      // s times the rotation axis
  return {(f.u + f.n * a) * inv + w * (g * b), (f.v + f.n * b) * inv - w * (g * a),
          (f.n - f.u * a - f.v * b) * inv};
}

// The frame turned by quarter turns about its normal: the principal
// directions swap places (|k_u| and |k_v| crossing) or change sign from one
// DP to the next, and coding that as a turn keeps the residual rotation small.
Frame quarter_turns(const Frame& f, std::int32_t turns) {
  switch (turns) {
  case 1: return {f.v, -f.u, f.n};
  case 2: return {-f.u, -f.v, f.n};
  case 3: return {-f.v, f.u, f.n};
  default: return f;
  }
}

int closest_turn(const Frame& straight, const Frame& truth) {
  int turns = 0;
  double closest = -1.0;
  for (int q = 0; q < 4; ++q) {
    const Frame g = quarter_turns(straight, q);
    const double c = glm::dot(g.u, truth.u) + glm::dot(g.v, truth.v) + glm::dot(g.n, truth.n);
    if (c > closest) closest = c, turns = q;
  }
  return turns;
}

Frame orthonormalized(const dvec3& u, const dvec3& n) {
  const dvec3 nn = normalized(n);
  const dvec3 uu = normalized(u - nn * glm::dot(u, nn));
  return {uu, glm::cross(nn, uu), nn};
}

// The first DP's frame is stored as float normal and dir_u: rebuilt the
// way every decoded frame is, it is exact up to float rounding.
Frame first_frame(const glm::vec3& normal, const glm::vec3& dir_u) { return orthonormalized(to_d(dir_u), to_d(normal)); }

// Quaternion (w, x, y, z) from "smallest three": the largest component's
// index and the other three in order, in units of step.
struct RotationCode {
  std::int32_t index = 0;
  std::array<std::int32_t, 3> c{0, 0, 0};
};

// One Newton step towards an orthonormal frame (n and u to unit length, u
// off n, v = n x u): exact to second order in the frames' rounding (format 3).
Frame renormalized(const dvec3& u, const dvec3& n) {
  const dvec3 nn = n * (1.5 - 0.5 * glm::dot(n, n));
  const dvec3 uo = u - nn * glm::dot(u, nn);
  const dvec3 uu = uo * (1.5 - 0.5 * glm::dot(uo, uo));
  return {uu, glm::cross(nn, uu), nn};
}

// Rebuilds the frame from the prediction and a rotation code. False when the
// code is not a valid unit quaternion. The three coded components hold at
// most 0.75 + 4 step < 1, so the rebuilt quaternion is a unit one up to
// rounding; format 3 uses it as it is and takes one Newton step on the
// frame, format 2 normalised both.
bool apply_rotation(const Frame& pred, const RotationCode& code, double step, FrameRounding rounding, Frame& out) {
  if (code.index < 0 || code.index > 3) return false;
  // Scalars, not an array indexed by code.index (a store and reload per DP);
  // the same operations in the same order, so the same rounding.
  const double a = double(code.c[0]) * step, b = double(code.c[1]) * step, c = double(code.c[2]) * step;
  const double sum = a * a + b * b + c * c;
  // The largest component is at least 1/2, so the others hold at most 3/4.
  if (!(sum <= 0.75 + 4.0 * step)) return false;
  const bool exact = rounding == FrameRounding::exact;
  const double largest = std::sqrt(exact ? std::max(0.0, 1.0 - sum) : 1.0 - sum);
  double w = a, x = b, y = c, z = largest; // index 3
  if (code.index == 0) w = largest, x = a, y = b, z = c;
  else if (code.index == 1) x = largest, y = b, z = c;
  else if (code.index == 2) y = largest, z = c;
  if (exact) { // format 2 normalised the quaternion; format 3's is a unit one up to rounding
    const double inv = 1.0 / std::sqrt(w * w + x * x + y * y + z * z);
    w *= inv, x *= inv, y *= inv, z *= inv;
  }
  // Columns 0 and 2 of the rotation matrix: the new u and n in the predicted frame.
  const dvec3 col_u(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w));
  const dvec3 col_n(2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y));
  const dvec3 u = pred.u * col_u.x + pred.v * col_u.y + pred.n * col_u.z;
  const dvec3 n = pred.u * col_n.x + pred.v * col_n.y + pred.n * col_n.z;
  out = exact ? orthonormalized(u, n) : renormalized(u, n);
  return true;
}

// Encoder side: the rotation code from a predicted to a true frame.
RotationCode rotation_code(const Frame& pred, const Frame& truth, double step) {
  // m(i, j) = pred_i . truth_j: the true axes in predicted coordinates.
  const dvec3 pa[3] = {pred.u, pred.v, pred.n}, ta[3] = {truth.u, truth.v, truth.n};
  double m[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = glm::dot(pa[i], ta[j]);
  std::array<double, 4> q; // w, x, y, z
  const double trace = m[0][0] + m[1][1] + m[2][2];
  if (trace > 0) {
    const double s = std::sqrt(trace + 1.0) * 2;
    q = {0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s};
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const double s = std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2;
    q = {(m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s};
  } else if (m[1][1] > m[2][2]) {
    const double s = std::sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2;
    q = {(m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s};
  } else {
    const double s = std::sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2;
    q = {(m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s};
  }
  int largest = 0;
  for (int k = 1; k < 4; ++k)
    if (std::fabs(q[k]) > std::fabs(q[largest])) largest = k;
  const double sign = q[largest] < 0 ? -1.0 : 1.0;
  RotationCode code;
  code.index = largest;
  for (int k = 0, j = 0; k < 4; ++k)
    if (k != largest) code.c[j++] = std::int32_t(std::lround(sign * q[k] / step));
  return code;
}

void store_frame(const Frame& f, DifferentialPoint& dp) {
  dp.dir_u = glm::vec3(f.u);
  dp.dir_v = glm::vec3(f.v);
  dp.normal = glm::vec3(f.n);
}

std::uint64_t colour_key(const DifferentialPoint& dp) {
  return std::uint64_t(dp.diffuse.r) | std::uint64_t(dp.diffuse.g) << 8 | std::uint64_t(dp.diffuse.b) << 16 |
         std::uint64_t(dp.specular.r) << 24 | std::uint64_t(dp.specular.g) << 32 |
         std::uint64_t(dp.specular.b) << 40;
}

bool residual_fits(double r) { return std::fabs(r) <= double(k_max_residual); }


// The position residual, in steps, of a DP at `offset` from its predecessor
// against prediction p, and the decoded tangent step (x, y) and predicted
// height zp it leaves the decoder.
void position_residual(const dvec3& offset, const Prediction& p, double ps, std::array<double, 3>& r, double& x,
                       double& y, double& zp) {
  r[0] = std::round((glm::dot(offset, p.frame.u) - p.step_x) / ps);
  r[1] = std::round((glm::dot(offset, p.frame.v) - p.step_y) / ps);
  x = p.step_x + ps * r[0], y = p.step_y + ps * r[1];
  zp = predicted_height(p, x, y);
  r[2] = std::round((glm::dot(offset, p.frame.n) - zp) / ps);
}

// The curvature codes of every DP (input order), |k_v|'s clamped to |k_u|'s.
struct CurvatureCodes {
  std::vector<std::int32_t> u, v;
};

CurvatureCodes curvature_codes(std::span<const DifferentialPoint> dps, double floor) {
  CurvatureCodes c;
  c.u.resize(dps.size()), c.v.resize(dps.size());
  for (std::size_t i = 0; i < dps.size(); ++i) {
    const std::int32_t cu = curvature_code(double(dps[i].k_u), floor);
    const std::int32_t cv = curvature_code(double(dps[i].k_v), floor);
    c.u[i] = cu, c.v[i] = std::abs(cv) > std::abs(cu) ? (cv < 0 ? -std::abs(cu) : std::abs(cu)) : cv;
  }
  return c;
}

struct Residuals {
  std::array<std::vector<std::int32_t>, k_stream_count> s;
  std::vector<std::int32_t> cu, cv; // the decoded curvature codes
};

// One DP's quantization against its prediction p: each writes residual i of
// its streams and the decoded value a reader will rebuild into `out`.
struct Quantizer {
  const DpqParams& params;
  double max_angle; // radians
  Residuals& res;

  // Position, in the predecessor's frame; returns the decoded tangent step (x, y).
  Status position(const DifferentialPoint& t, const Prediction& p, std::size_t i, std::uint32_t id,
                  DifferentialPoint& out, double& x, double& y) const {
    const double ps = params.position_step;
    const bool first = i == 0;
    std::array<double, 3> r{0.0, 0.0, 0.0};
    double zp = 0.0;
    if (first) x = p.step_x, y = p.step_y;
    else position_residual(to_d(t.position) - p.origin, p, ps, r, x, y, zp);
    if (!residual_fits(r[0]) || !residual_fits(r[1]) || !residual_fits(r[2]))
      return make_error(ErrorCode::out_of_range,
                        "DP " + std::to_string(id) + " is too far from its predecessor for the position step");
    res.s[s_pos_x][i] = std::int32_t(r[0]), res.s[s_pos_y][i] = std::int32_t(r[1]), res.s[s_pos_z][i] = std::int32_t(r[2]);
    const double z = zp + ps * r[2];
    out.position = first ? t.position : glm::vec3(p.origin + p.frame.u * x + p.frame.v * y + p.frame.n * z);
    return {};
  }

  // Frame: the rotation from the predicted one (tilted along the decoded step
  // (x, y), turned by the closest quarter turns).
  void frame(const DifferentialPoint& t, const Prediction& p, std::size_t i, double x, double y,
             DifferentialPoint& out) const {
    const Frame truth = frame_of(t);
    const Frame straight = i == 0 ? first_frame(t.normal, t.dir_u) : tilted_frame(p.frame, p.k_u, p.k_v, x, y, k_written_rounding);
    const std::int32_t turns = closest_turn(straight, truth); // leaves the smallest rotation
    const Frame pf = quarter_turns(straight, turns);
    res.s[s_rot_turn][i] = turns;
    std::int32_t fine = 0;
    double step = params.frame_step;
    Frame f;
    const RotationCode code = rotation_within_bound(t, pf, truth, fine, step, f);
    res.s[s_rot_fine][i] = fine;
    res.s[s_rot_index][i] = code.index;
    res.s[s_rot_a][i] = code.c[0], res.s[s_rot_b][i] = code.c[1], res.s[s_rot_c][i] = code.c[2];
    store_frame(f, out);
  }

  // The error is judged on the stored floats, as a reader sees them. A large
  // residual rotation can miss the bound on the coarse grid (its largest
  // component, rebuilt from the others, amplifies their rounding by up to 2);
  // such rare DPs are coded on a 4x finer grid (fine = 1), the code nudged
  // to its best neighbour if rounding still pushes it past the bound.
  // `decoded`: the frame the returned code rebuilds (as apply_rotation does).
  RotationCode rotation_within_bound(const DifferentialPoint& t, const Frame& pf, const Frame& truth,
                                     std::int32_t& fine, double& step, Frame& decoded) const {
    const auto angle_of = [&](const RotationCode& c, double st, Frame& g) {
      if (!apply_rotation(pf, c, st, k_written_rounding, g)) return std::numeric_limits<double>::infinity();
      DifferentialPoint probe = t;
      store_frame(g, probe);
      return frame_angle_radians(probe, t);
    };
    RotationCode code = rotation_code(pf, truth, step);
    if (angle_of(code, step, decoded) <= max_angle) return code;
    fine = 1, step = params.frame_step * k_fine_frame_step;
    code = rotation_code(pf, truth, step);
    RotationCode best = code;
    double best_angle = angle_of(code, step, decoded);
    for (int d = 0; d < 27 && best_angle > max_angle; ++d) {
      RotationCode c = code;
      c.c[0] += d % 3 - 1, c.c[1] += d / 3 % 3 - 1, c.c[2] += d / 9 - 1;
      Frame g;
      const double a = angle_of(c, step, g);
      if (a < best_angle) best_angle = a, best = c, decoded = g;
    }
    return best;
  }

  // Curvatures: the DP's codes (curvature_codes) against the predicted ones.
  void curvatures(std::int32_t cu, std::int32_t cv, const Prediction& p, std::size_t i, DifferentialPoint& out) const {
    res.s[s_k_u][i] = cu - p.cu, res.s[s_k_v][i] = cv - p.cv;
    res.cu[i] = cu, res.cv[i] = cv;
    out.k_u = float(curvature_from_code(cu, params.curvature_floor));
    out.k_v = float(curvature_from_code(cv, params.curvature_floor));
  }
};

// Encodes dps in the given order into residual streams; `decoded` receives
// what the decoder will reconstruct.
Status predict_and_quantize(std::span<const DifferentialPoint> dps, std::span<const std::uint32_t> order,
                            std::size_t stride, std::uint8_t predictor, const DpqParams& params,
                            const std::vector<std::uint32_t>& palette_index, const CurvatureCodes& codes,
                            Residuals& res, std::vector<DifferentialPoint>& decoded) {
  const std::size_t n = dps.size();
  for (auto& s : res.s) s.assign(n, 0);
  res.cu.assign(n, 0), res.cv.assign(n, 0);
  decoded.assign(n, DifferentialPoint{});
  const Decoded d{decoded, res.cu, res.cv, stride, predictor, n ? to_d(dps[order[0]].position) : dvec3(0.0)};
  const Quantizer q{params, dpq_max_frame_error_degrees(params) * k_pi / 180.0, res};
  for (std::size_t i = 0; i < n; ++i) {
    const DifferentialPoint& t = dps[order[i]];
    DifferentialPoint& out = decoded[i];
    const Prediction p = predict(d, i);
    double x = 0.0, y = 0.0;
    if (Status s = q.position(t, p, i, order[i], out, x, y); !s) return s;
    q.frame(t, p, i, x, y, out);
    q.curvatures(codes.u[order[i]], codes.v[order[i]], p, i, out);
    // Colour: the palette index, against the predecessor's.
    const std::uint32_t idx = palette_index[order[i]];
    const std::uint32_t prev_idx = i == 0 ? 0 : palette_index[order[i - 1]];
    res.s[s_colour][i] = std::int32_t(idx) - std::int32_t(prev_idx);
    out.diffuse = t.diffuse;
    out.specular = t.specular;
  }
  return {};
}

// The context of residual i of a stream. On a grid (a row stride): how large
// the residuals of its predecessor and of the DP above it were, 0, +-1 or
// more each, summed; residuals come in runs where the prediction is poor
// (rows near a patch's collapsed edge, places the surface bends sharply).
// Without one: whether the predecessor's was zero (finer contexts learn too
// slowly on the few hundred DPs of a sparse chunk).
// `previous` is r[i - 1] (unused for i = 0), passed in by the caller that
// holds it in a register: in the decoder the context chooses the next
// decision's model, so a store and reload of the value just decoded would
// sit on its serial chain.
inline int residual_context(std::span<const std::int32_t> r, std::size_t i, std::size_t stride, std::int32_t previous) {
  if (stride == 0) return i >= 1 && previous == 0 ? 1 : 0;
  const auto level = [](std::int32_t v) { return v == 0 ? 0 : v == 1 || v == -1 ? 1 : 2; };
  return (i >= 1 ? level(previous) : 0) + (i >= stride ? level(r[i - stride]) : 0);
}

void range_code(const Residuals& res, bool with_colour, std::size_t stride, std::vector<std::uint8_t>& out) {
  detail::RangeEncoder rc(out);
  for (int s = 0; s < k_stream_count; ++s) {
    if (s == s_colour && !with_colour) continue;
    detail::IntModel model;
    const std::vector<std::int32_t>& r = res.s[s];
    std::int32_t previous = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      detail::encode_int(rc, model, residual_context(r, i, stride, previous), r[i]);
      previous = r[i];
    }
  }
  rc.finish();
}

// The row stride of a chunk in sampling order that is a regular grid: the
// divisor s of the DP count (2 <= s <= count / 2) whose DPs i and i - s are
// closest on average, if that is at most twice the distance between
// consecutive DPs; 0 when there is none. Distances are averaged over at most
// 256 evenly spread DPs.
std::size_t grid_stride(std::span<const DifferentialPoint> dps) {
  const std::size_t n = dps.size();
  const auto mean_distance = [&](std::size_t lag) {
    const std::size_t step = std::max<std::size_t>(1, (n - lag) / 256);
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t i = lag; i < n; i += step, ++count) sum += glm::length(to_d(dps[i].position) - to_d(dps[i - lag].position));
    return sum / double(count);
  };
  if (n < 4) return 0;
  std::size_t best = 0;
  double best_distance = 2.0 * mean_distance(1);
  for (std::size_t s = 2; s <= n / 2; ++s) {
    if (n % s != 0) continue;
    const double d = mean_distance(s);
    if (d < best_distance) best_distance = d, best = s;
  }
  return best;
}

// Predictors the encoder tries on a grid: sparse grids want the nearest
// taps, dense ones the low-noise wide ones.
constexpr std::array<std::uint8_t, 3> k_grid_predictors{0, k_step_central | k_curv_wide, k_step_wide | k_curv_wide};


// One way to code a chunk: an order, and on a grid in sampling order its
// row stride and predictor.
struct Candidate {
  DpqOrder kind = DpqOrder::input;
  std::vector<std::uint32_t> order;
  std::size_t stride = 0;
  std::uint8_t predictor = 0;
};

// The candidates of an order request: with `best`, sampling and chain
// order, and where sampling order is a grid, also its rows with each grid
// predictor (a simplified patch can pass for a grid and still code smaller as
// a chain). Morton order is no candidate of `best`: encoded exhaustively, it
// was the smallest on no chunk of any shipped model, so `best` no longer pays
// for its sort and its estimate; it is coded when asked for.
std::vector<Candidate> candidates_for(std::span<const DifferentialPoint> dps, DpqOrder request) {
  const std::size_t stride = request == DpqOrder::input || request == DpqOrder::best ? grid_stride(dps) : 0;
  std::vector<DpqOrder> orders{request};
  if (request == DpqOrder::best) orders = {DpqOrder::input, DpqOrder::chain};
  std::vector<Candidate> out;
  for (DpqOrder kind : orders) {
    const detail::PointOrder po = kind == DpqOrder::input    ? detail::PointOrder::input
                                  : kind == DpqOrder::morton ? detail::PointOrder::morton
                                                             : detail::PointOrder::chain;
    // With `best`, chain order is left to the caller (needs_order), which
    // computes it only where it may be chosen.
    std::vector<std::uint32_t> order;
    if (kind != DpqOrder::chain || request != DpqOrder::best) order = detail::point_order(dps, po);
    out.push_back({kind, order, 0, 0});
    if (kind == DpqOrder::input && stride != 0)
      for (std::uint8_t predictor : k_grid_predictors) out.push_back({kind, order, stride, predictor});
  }
  return out;
}

// A `best` chain candidate whose order is not computed yet.
bool needs_order(const Candidate& c) { return c.kind == DpqOrder::chain && c.order.empty(); }

// The most DPs estimated_bits looks at per candidate. Measured with 256:
// dense grid 70 byte-identical and its encode 1.2x faster, but `dpbuild
// teapot` 1.8% larger (89,486 against 87,939 B: its hierarchy's larger
// irregular chunks choose worse) and grid 28 0.1%; 1024 costs the same 1.8%.
constexpr std::size_t k_estimate_samples = 2048;

std::size_t estimate_step(std::size_t n) { return std::max<std::size_t>(1, n / k_estimate_samples); }
// How many DPs estimated_bits looks at: 1, 1 + step, ... below n.
std::uint64_t estimate_samples(std::size_t n) { return n <= 1 ? 0 : (n - 2) / estimate_step(n) + 1; }

// Best order estimates only consider chain order when sampling order's best
// candidate is estimated above this many bits a sampled DP: chain order (a
// nearest-neighbour search, 19% of the default store's encode instructions) was
// chosen on the default teapot store only where sampling order estimated
// about 60 or more, on dense grids never; skipping it below 30 leaves every
// teapot store tested byte-identical (bench/results/codecs.md).
constexpr std::uint64_t k_chain_worthwhile_bits = 30;

// About the bits the range coder spends on one residual: its Elias-gamma
// length. (The empirical entropy of each stream, tried instead, chose worse
// on the irregular sets: teapot grid 70 with 16.4% kept, +3.5% against every
// candidate encoded, against +1.2% with these lengths.)
std::uint64_t gamma_bits(double r) {
  const double m = std::min(std::fabs(r), double(k_max_residual));
  return m == 0.0 ? 1 : 2 * std::uint64_t(std::bit_width(std::uint32_t(m))) + 1;
}

// Decoded positions are off the true ones by up to half a position step per
// axis, and that noise is what separates the grid predictors (the wide one
// weighs it least: on a smooth dense grid the true positions give it and the
// central difference the same residuals, and it codes 12 to 17% smaller).
// The estimate's positions are shaken by as much, from a fixed hash, so the
// choice (and the store) stays deterministic.
void shake_positions(std::span<DifferentialPoint> dps, double position_step) {
  const float half_step = float(0.5 * position_step);
  for (std::size_t i = 0; i < dps.size(); ++i) {
    std::uint64_t z = (std::uint64_t(i) + 1) * 0x9E3779B97F4A7C15ull;
    for (int k = 0; k < 3; ++k) {
      z ^= z >> 31, z *= 0xBF58476D1CE4E5B9ull, z ^= z >> 29;
      dps[i].position[k] += half_step * (float(z >> 40) * 0x1.0p-23f - 1.0f);
    }
  }
}

// A rough size, in bits, of a candidate's position and curvature residuals,
// from at most k_estimate_samples DPs spread evenly over the chunk. The true
// DPs stand in for the decoded ones, so every sampled DP is predicted alone,
// with no chain through the others. Frames are left out: every candidate
// predicts them from the predecessor the same way.
// `ordered`, `ou`, `ov`: the chunk's DPs and curvature codes in c's order.
std::uint64_t estimated_bits(const Candidate& c, const DpqParams& params, std::span<const DifferentialPoint> ordered,
                             std::span<const std::int32_t> ou, std::span<const std::int32_t> ov) {
  const std::size_t n = ordered.size();
  if (n == 0) return 0;
  const Decoded d{ordered, ou, ov, c.stride, c.predictor, to_d(ordered[0].position)};
  const std::size_t step = estimate_step(n);
  std::uint64_t bits = 0;
  for (std::size_t i = 1; i < n; i += step) {
    const Prediction p = predict(d, i);
    std::array<double, 3> r;
    double x, y, zp;
    position_residual(to_d(ordered[i].position) - p.origin, p, params.position_step, r, x, y, zp);
    bits += gamma_bits(r[0]) + gamma_bits(r[1]) + gamma_bits(r[2]);
    bits += gamma_bits(double(ou[i] - p.cu)) + gamma_bits(double(ov[i] - p.cv));
  }
  return bits;
}

// Format 4's entropy stage (plane_coder.hpp): the residual streams in one
// zstd frame, the colour indices (only with a palette of two or more) in a
// second. Measured (dp_bench_codecs, level 19): one frame per field (position
// x/y, z, turns and flags, rotation, curvatures) was 4% larger on the default
// teapot store, whose chunks of a few hundred DPs pay for every frame's
// Huffman table, and 1.6% larger on dense grid 70.
std::span<const std::vector<int>> plane_groups(bool with_colour) {
  static const std::vector<std::vector<int>> groups{
      {s_pos_x, s_pos_y, s_pos_z, s_rot_turn, s_rot_fine, s_rot_index, s_rot_a, s_rot_b, s_rot_c, s_k_u, s_k_v},
      {s_colour}};
  return std::span<const std::vector<int>>(groups).first(with_colour ? 2 : 1);
}

// zstd's level for format 4. Its optimal parsing (levels 16 and up) finds the
// runs of zeros of dense grids, but costs encoding time: measured against 19,
// level 15 is 0.7% larger on the default teapot store and 2.4% on dense grid
// 70, and encodes 2.2x (default store) to 3.3x (grid 70) faster; level 12
// was 13% larger on grid 70.
constexpr int k_plane_zstd_level = 15;

// Zero bytes after format 4's frames that keep a payload of `count` DPs at
// most k_dpq_max_dps_per_byte DPs a byte (store.hpp: a reader refuses more
// before allocating), however well zstd compresses a constant chunk.
std::size_t plane_padding(std::size_t count, std::size_t bytes) {
  const std::size_t least = count > 64 ? (count - 64 + k_dpq_max_dps_per_byte - 1) / k_dpq_max_dps_per_byte : 0;
  return bytes < least ? least - bytes : 0;
}

// The payload of candidate c from its residuals.
void write_payload(std::span<const DifferentialPoint> dps, const Candidate& c,
                   const std::vector<DifferentialPoint>& palette, const Residuals& res, DpqProfile profile,
                   std::vector<std::uint8_t>& payload) {
  ByteWriter w(payload);
  const bool fast = profile == DpqProfile::fast;
  w.put(fast ? k_dpq_format_fast : k_dpq_format);
  w.put(std::uint8_t(c.kind));
  w.put(fast ? k_entropy_planes : k_entropy_range); // entropy stage
  w.put(c.predictor);
  w.put(std::uint32_t(dps.size()));
  w.put(std::uint32_t(c.stride));
  const DifferentialPoint first = dps.empty() ? DifferentialPoint{} : dps[c.order[0]];
  for (int k = 0; k < 3; ++k) w.put(first.position[k]);
  for (int k = 0; k < 3; ++k) w.put(first.normal[k]);
  for (int k = 0; k < 3; ++k) w.put(first.dir_u[k]);
  w.put(std::uint16_t(palette.size()));
  for (const DifferentialPoint& col : palette) {
    w.put(col.diffuse.r), w.put(col.diffuse.g), w.put(col.diffuse.b);
    w.put(col.specular.r), w.put(col.specular.g), w.put(col.specular.b);
  }
  if (dps.empty()) return;
  if (!fast) return range_code(res, palette.size() > 1, c.stride, payload);
  std::array<std::span<const std::int32_t>, k_stream_count> streams;
  for (int k = 0; k < k_stream_count; ++k) streams[k] = res.s[k];
  detail::encode_planes(streams, plane_groups(palette.size() > 1), k_plane_zstd_level, payload);
  payload.resize(payload.size() + plane_padding(dps.size(), payload.size()), 0);
}

} // namespace


Status encode_dpq(std::span<const DifferentialPoint> dps, const DpqParams& params, const DpqEncodeOptions& options,
                  std::vector<std::uint8_t>& out) {
  if (Status s = validate_dpq_params(params); !s) return s;
  if (dps.size() > std::numeric_limits<std::uint32_t>::max())
    return make_error(ErrorCode::out_of_range, "chunk of " + std::to_string(dps.size()) + " DPs");
  for (std::size_t i = 0; i < dps.size(); ++i)
    if (!is_finite(dps[i])) return make_error(ErrorCode::non_finite, "DP " + std::to_string(i) + " is not finite");

  std::vector<DifferentialPoint> palette;
  std::vector<std::uint32_t> palette_index(dps.size());
  {
    std::map<std::uint64_t, std::uint32_t> seen;
    for (std::size_t i = 0; i < dps.size(); ++i) {
      auto [it, added] = seen.emplace(colour_key(dps[i]), std::uint32_t(palette.size()));
      if (added) palette.push_back(dps[i]);
      palette_index[i] = it->second;
    }
    if (palette.size() > k_max_palette)
      return make_error(ErrorCode::out_of_range, std::to_string(palette.size()) + " distinct colours in a chunk (max 65535)");
  }

  const CurvatureCodes codes = curvature_codes(dps, params.curvature_floor);
  std::vector<Candidate> candidates = candidates_for(dps, options.order);
  std::size_t chosen = 0;
  if (!options.exhaustive && candidates.size() > 1) {
    std::uint64_t fewest = std::numeric_limits<std::uint64_t>::max();
    std::vector<DifferentialPoint> ordered;
    std::vector<std::int32_t> ou, ov;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      if (needs_order(candidates[k])) { // ordered only where sampling order codes poorly
        if (fewest <= k_chain_worthwhile_bits * estimate_samples(dps.size())) continue;
        candidates[k].order = detail::point_order(dps, detail::PointOrder::chain);
      }
      if (k == 0 || candidates[k].kind != candidates[k - 1].kind) { // the sampling-order candidates share one order
        const std::vector<std::uint32_t>& order = candidates[k].order;
        ordered.resize(dps.size()), ou.resize(dps.size()), ov.resize(dps.size());
        for (std::size_t i = 0; i < dps.size(); ++i)
          ordered[i] = dps[order[i]], ou[i] = codes.u[order[i]], ov[i] = codes.v[order[i]];
        shake_positions(ordered, params.position_step);
      }
      const std::uint64_t bits = estimated_bits(candidates[k], params, ordered, ou, ov);
      if (bits < fewest) fewest = bits, chosen = k;
    }
  }
  for (std::size_t k = 0; k < candidates.size(); ++k)
    if (needs_order(candidates[k]) && (options.exhaustive || k == chosen))
      candidates[k].order = detail::point_order(dps, detail::PointOrder::chain);
  std::vector<std::uint8_t> best;
  Residuals res;
  std::vector<DifferentialPoint> decoded;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (!options.exhaustive && k != chosen) continue;
    const Candidate& c = candidates[k];
    if (Status s = predict_and_quantize(dps, c.order, c.stride, c.predictor, params, palette_index, codes, res, decoded);
        !s)
      return s;
    std::vector<std::uint8_t> payload;
    write_payload(dps, c, palette, res, options.profile, payload);
    if (best.empty() || payload.size() < best.size()) best = std::move(payload);
  }
  out.insert(out.end(), best.begin(), best.end());
  return {};
}

namespace {

// A payload's fixed header, palette and residual bytes, validated.
struct DpqPayload {
  FrameRounding rounding = k_written_rounding; // format 3 newton, format 2 exact
  std::uint8_t entropy = k_entropy_range;
  std::uint8_t predictor = 0;
  std::uint32_t count = 0, stride = 0;
  glm::vec3 origin{0.0f}, first_normal{0.0f}, first_u{0.0f};
  std::uint16_t palette_count = 0;
  std::span<const std::uint8_t> palette_bytes, body;
};

Status check_first_dp(const DpqPayload& h) {
  for (const glm::vec3& v : {h.origin, h.first_normal, h.first_u})
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      return make_error(ErrorCode::non_finite, "dpq first DP is not finite");
  if (h.count > 0) { // a frame needs a unit normal and a dir_u off it
    const dvec3 n = to_d(h.first_normal), u = to_d(h.first_u);
    if (std::fabs(glm::dot(n, n) - 1.0) > 1e-3 || glm::length(glm::cross(n, u)) < 0.5)
      return make_error(ErrorCode::corrupt, "dpq first DP has no valid frame");
  }
  return {};
}

// Reads and checks everything before the residual streams; expected_count is the chunk table's.
Status read_dpq_payload(std::span<const std::uint8_t> payload, std::size_t expected_count, DpqPayload& h) {
  ByteReader r(payload);
  std::uint8_t format = 0, order = 0;
  r.get(format), r.get(order), r.get(h.entropy), r.get(h.predictor), r.get(h.count), r.get(h.stride);
  for (int k = 0; k < 3; ++k) r.get(h.origin[k]);
  for (int k = 0; k < 3; ++k) r.get(h.first_normal[k]);
  for (int k = 0; k < 3; ++k) r.get(h.first_u[k]);
  r.get(h.palette_count);
  if (r.failed())
    return make_error(ErrorCode::truncated, "dpq payload of " + std::to_string(payload.size()) +
                                                " bytes is shorter than its " + std::to_string(k_fixed_header_bytes) +
                                                "-byte header");
  if (format != k_dpq_format && format != k_dpq_format_exact && format != k_dpq_format_fast)
    return make_error(ErrorCode::unsupported_version, "dpq payload format " + std::to_string(format) +
                                                          ", this build reads " + std::to_string(k_dpq_format_exact) +
                                                          " to " + std::to_string(k_dpq_format_fast));
  h.rounding = format == k_dpq_format_exact ? FrameRounding::exact : k_written_rounding;
  const std::uint8_t entropy = format == k_dpq_format_fast ? k_entropy_planes : k_entropy_range;
  if (order > std::uint8_t(DpqOrder::chain) || h.entropy != entropy || (h.predictor & ~k_predictor_mask) != 0)
    return make_error(ErrorCode::corrupt, "dpq payload header has unknown order / entropy / predictor values");
  if (h.count != expected_count)
    return make_error(ErrorCode::corrupt, "dpq payload holds " + std::to_string(h.count) +
                                              " DPs, the chunk table says " + std::to_string(expected_count));
  // A row needs two DPs and a row above it; predictors only exist for rows.
  if ((h.stride != 0 && (h.stride < 2 || h.stride >= h.count)) || (h.stride == 0 && h.predictor != 0))
    return make_error(ErrorCode::corrupt, "dpq row stride " + std::to_string(h.stride) + " (predictor " +
                                              std::to_string(h.predictor) + ") for " + std::to_string(h.count) +
                                              " DPs");
  if (Status s = check_first_dp(h); !s) return s;
  if ((h.count == 0) != (h.palette_count == 0) || h.palette_count > h.count)
    return make_error(ErrorCode::corrupt, "dpq palette of " + std::to_string(h.palette_count) + " colours for " +
                                              std::to_string(h.count) + " DPs");
  if (!r.get_bytes(std::size_t(h.palette_count) * 6, h.palette_bytes))
    return make_error(ErrorCode::truncated, "dpq palette runs past the end of the payload");
  r.get_bytes(r.remaining(), h.body);
  if (h.count == 0 && !h.body.empty())
    return make_error(ErrorCode::corrupt, "dpq payload of an empty chunk has trailing bytes");
  return {};
}

// Format 4's entropy stage: the plane groups, then exactly plane_padding zero bytes.
Status decode_planes(const DpqPayload& h, std::size_t header_bytes, Residuals& res) {
  const bool with_colour = h.palette_count > 1;
  std::array<std::vector<std::int32_t>*, k_stream_count> streams;
  for (int s = 0; s < k_stream_count; ++s) streams[s] = &res.s[s];
  std::size_t used = 0;
  if (Status s = detail::decode_planes(h.body, h.count, plane_groups(with_colour), streams, used); !s) return s;
  if (!with_colour) res.s[s_colour].assign(h.count, 0);
  const std::size_t padding = plane_padding(h.count, header_bytes + used);
  if (h.body.size() - used != padding ||
      std::any_of(h.body.begin() + std::ptrdiff_t(used), h.body.end(), [](std::uint8_t b) { return b != 0; }))
    return make_error(ErrorCode::corrupt, "dpq planes end after " + std::to_string(used) + " of " +
                                              std::to_string(h.body.size()) + " bytes, not followed by " +
                                              std::to_string(padding) + " zero bytes");
  return {};
}

// One range-coded stream into r. Returns r.size(), or the index of the
// residual that is malformed or runs past the input.
std::size_t decode_stream(detail::RangeDecoder& rc, std::span<std::int32_t> r, std::size_t stride) {
  detail::IntModel model;
  std::int32_t last = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (!detail::decode_int(rc, model, residual_context(r, i, stride, last), last) || rc.overrun()) return i;
    r[i] = last;
  }
  return r.size();
}

// Entropy stage: every stream holds exactly h.count values, and they use the whole body.
Status decode_residuals(const DpqPayload& h, std::size_t header_bytes, Residuals& res) {
  if (h.entropy == k_entropy_planes) return decode_planes(h, header_bytes, res);
  const bool with_colour = h.palette_count > 1;
  detail::RangeDecoder rc(h.body);
  for (int s = 0; s < k_stream_count; ++s) {
    if (s == s_colour && !with_colour) {
      res.s[s].assign(h.count, 0);
      continue;
    }
    res.s[s].resize(h.count);
    if (const std::size_t i = decode_stream(rc, res.s[s], h.stride); i < h.count)
      return make_error(rc.overrun() ? ErrorCode::truncated : ErrorCode::corrupt,
                        "dpq residual stream " + std::to_string(s) + " ends early or is malformed at DP " +
                            std::to_string(i));
  }
  if (rc.consumed() != h.body.size())
    return make_error(ErrorCode::corrupt, "dpq residuals end after " + std::to_string(rc.consumed()) + " of " +
                                              std::to_string(h.body.size()) + " bytes");
  return {};
}

// Prediction stage: DP i from its prediction and residuals, straight into dp.
// The reverse of Quantizer, value for value.
struct Reconstructor {
  const DpqPayload& h;
  const DpqParams& params;
  double epsilon, delta;
  Residuals& res;

  Status dp_at(std::uint32_t i, const Prediction& p, std::int32_t& colour, DifferentialPoint& dp) const {
    const auto fail = [&](const std::string& what) {
      return Status(make_error(ErrorCode::corrupt, "dpq DP " + std::to_string(i) + ": " + what));
    };
    const bool first = i == 0;
    const double ps = params.position_step;
    dp.reserved[0] = dp.reserved[1] = 0; // every other field is set below (no 72-byte clear per DP)
    const std::int32_t rx = res.s[s_pos_x][i], ry = res.s[s_pos_y][i], rz = res.s[s_pos_z][i];
    const double x = p.step_x + ps * double(rx), y = p.step_y + ps * double(ry);
    if (first) {
      if (rx != 0 || ry != 0 || rz != 0) return fail("the first DP has a position residual");
      dp.position = h.origin;
    } else {
      const double z = predicted_height(p, x, y) + ps * double(rz);
      dp.position = glm::vec3(p.origin + p.frame.u * x + p.frame.v * y + p.frame.n * z);
    }
    if (!std::isfinite(dp.position.x) || !std::isfinite(dp.position.y) || !std::isfinite(dp.position.z))
      return fail("position is not finite");

    const RotationCode code{res.s[s_rot_index][i], {res.s[s_rot_a][i], res.s[s_rot_b][i], res.s[s_rot_c][i]}};
    const std::int32_t turns = res.s[s_rot_turn][i], fine = res.s[s_rot_fine][i];
    if (turns < 0 || turns > 3) return fail("invalid quarter-turn count");
    if (fine != 0 && fine != 1) return fail("invalid frame precision flag");
    Frame f;
    const Frame straight = first ? first_frame(h.first_normal, h.first_u) : tilted_frame(p.frame, p.k_u, p.k_v, x, y, h.rounding);
    const double step = fine ? params.frame_step * k_fine_frame_step : params.frame_step;
    if (!apply_rotation(quarter_turns(straight, turns), code, step, h.rounding, f)) return fail("invalid rotation code");
    store_frame(f, dp);

    const std::int64_t cu_next = std::int64_t(p.cu) + res.s[s_k_u][i], cv_next = std::int64_t(p.cv) + res.s[s_k_v][i];
    if (std::llabs(cu_next) > k_max_curvature_code || std::llabs(cv_next) > std::llabs(cu_next))
      return fail("curvature code out of range or |k_v| > |k_u|");
    const std::int32_t cu = std::int32_t(cu_next), cv = std::int32_t(cv_next);
    res.cu[i] = cu, res.cv[i] = cv;
    dp.k_u = float(curvature_from_code(cu, params.curvature_floor));
    dp.k_v = float(curvature_from_code(cv, params.curvature_floor));
    if (!std::isfinite(dp.k_u)) return fail("curvature overflows");
    dp.lambda_u = half_width(dp.k_u, epsilon, delta);
    dp.lambda_v = half_width(dp.k_v, epsilon, delta);
    // Frames and half-widths from parameters that overflow float (a header's
    // delta beyond float range, a frame from a position of 1e38) end here.
    if (!is_finite(dp)) return Status(make_error(ErrorCode::non_finite, "dpq DP " + std::to_string(i) + " is not finite"));

    const std::int64_t colour_next = std::int64_t(colour) + res.s[s_colour][i];
    if (colour_next < 0 || colour_next >= h.palette_count) return fail("palette index out of range");
    colour = std::int32_t(colour_next);
    const std::uint8_t* c = h.palette_bytes.data() + std::size_t(colour) * 6;
    dp.diffuse = Rgb8{c[0], c[1], c[2]};
    dp.specular = Rgb8{c[3], c[4], c[5]};
    return {};
  }
};

} // namespace

Status decode_dpq(std::span<const std::uint8_t> payload, const DpqParams& params, double epsilon, double delta,
                  std::span<DifferentialPoint> out) {
  if (Status s = validate_dpq_params(params); !s) return s;
  DpqPayload h;
  if (Status s = read_dpq_payload(payload, out.size(), h); !s) return s;
  if (h.count == 0) return {};
  Residuals res;
  if (Status s = decode_residuals(h, payload.size() - h.body.size(), res); !s) return s;
  res.cu.assign(h.count, 0), res.cv.assign(h.count, 0);
  const Decoded d{out, res.cu, res.cv, h.stride, h.predictor, to_d(h.origin)};
  const Reconstructor rebuild{h, params, epsilon, delta, res};
  std::int32_t colour = 0;
  for (std::uint32_t i = 0; i < h.count; ++i)
    if (Status s = rebuild.dp_at(i, predict(d, i), colour, out[i]); !s) return s;
  return {};
}

} // namespace dp
