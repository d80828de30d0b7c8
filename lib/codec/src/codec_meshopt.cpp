#include <dp/differential_point.hpp>
#include <dp/bytes.hpp>
#include <dp/codec_meshopt.hpp>
#include <dp/compare.hpp>

#include <meshoptimizer.h>
#include <zstd.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>

namespace dp {
namespace {

constexpr std::uint8_t k_meshopt_format = 1;
constexpr std::size_t k_head = 4 + 4 + 12 + 8;
constexpr std::size_t k_stream_sizes[4] = {12, 8, 8, 8};
constexpr int k_zstd_level = 19;

std::array<float, 4> quaternion_of(const DifferentialPoint& dp) { // x, y, z, w of the matrix [u v n]
  const glm::dvec3 u(dp.dir_u), v(dp.dir_v), n(dp.normal);
  const double m00 = u.x, m11 = v.y, m22 = n.z;
  double x, y, z, w;
  const double trace = m00 + m11 + m22;
  if (trace > 0) {
    const double s = std::sqrt(trace + 1.0) * 2;
    w = 0.25 * s, x = (v.z - n.y) / s, y = (n.x - u.z) / s, z = (u.y - v.x) / s;
  } else if (m00 > m11 && m00 > m22) {
    const double s = std::sqrt(1.0 + m00 - m11 - m22) * 2;
    w = (v.z - n.y) / s, x = 0.25 * s, y = (v.x + u.y) / s, z = (n.x + u.z) / s;
  } else if (m11 > m22) {
    const double s = std::sqrt(1.0 + m11 - m00 - m22) * 2;
    w = (n.x - u.z) / s, x = (v.x + u.y) / s, y = 0.25 * s, z = (n.y + v.z) / s;
  } else {
    const double s = std::sqrt(1.0 + m22 - m00 - m11) * 2;
    w = (u.y - v.x) / s, x = (n.x + u.z) / s, y = (n.y + v.z) / s, z = 0.25 * s;
  }
  return {float(x), float(y), float(z), float(w)};
}

void frame_of_quaternion(const float* q, DifferentialPoint& dp) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const glm::dvec3 u(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w));
  const glm::dvec3 n(2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y));
  const glm::dvec3 nn = glm::normalize(n);
  const glm::dvec3 uu = glm::normalize(u - nn * glm::dot(u, nn));
  dp.normal = glm::vec3(nn);
  dp.dir_u = glm::vec3(uu);
  dp.dir_v = glm::vec3(glm::cross(nn, uu));
}

std::size_t streams_bound(std::size_t n) {
  std::size_t total = 0;
  for (std::size_t s : k_stream_sizes) total += 4 + meshopt_encodeVertexBufferBound(n, s);
  return total;
}

Status build(std::span<const DifferentialPoint> dps, int quat_bits, int exp_bits, const glm::vec3& origin,
             double step, std::vector<std::uint8_t>& out) {
  const std::size_t n = dps.size();
  std::vector<std::int32_t> pos(n * 3);
  std::vector<float> quat(n * 4), curv(n * 2);
  std::vector<std::uint8_t> colour(n * 8, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double q = std::round(double(dps[i].position[k] - origin[k]) / step);
      if (!(std::fabs(q) < 2e9)) return make_error(ErrorCode::out_of_range, "meshopt: position out of the int32 grid");
      pos[i * 3 + k] = std::int32_t(q);
    }
    const std::array<float, 4> q = quaternion_of(dps[i]);
    std::copy(q.begin(), q.end(), quat.begin() + std::ptrdiff_t(i * 4));
    curv[i * 2] = dps[i].k_u, curv[i * 2 + 1] = dps[i].k_v;
    const DifferentialPoint& d = dps[i];
    const std::uint8_t c[6] = {d.diffuse.r, d.diffuse.g, d.diffuse.b, d.specular.r, d.specular.g, d.specular.b};
    std::memcpy(colour.data() + i * 8, c, 6);
  }
  std::vector<std::uint8_t> quat_filtered(n * 8), curv_filtered(n * 8);
  meshopt_encodeFilterQuat(quat_filtered.data(), n, 8, quat_bits, quat.data());
  meshopt_encodeFilterExp(curv_filtered.data(), n * 2, 4, exp_bits, curv.data());
  const void* streams[4] = {pos.data(), quat_filtered.data(), curv_filtered.data(), colour.data()};
  std::vector<std::uint8_t> body;
  for (int s = 0; s < 4; ++s) {
    std::vector<std::uint8_t> enc(meshopt_encodeVertexBufferBound(n, k_stream_sizes[s]));
    const std::size_t len = meshopt_encodeVertexBuffer(enc.data(), enc.size(), streams[s], n, k_stream_sizes[s]);
    if (len == 0) return make_error(ErrorCode::invalid_argument, "meshopt vertex encoder failed");
    ByteWriter(body).put(std::uint32_t(len));
    body.insert(body.end(), enc.begin(), enc.begin() + std::ptrdiff_t(len));
  }
  out.clear();
  ByteWriter w(out);
  w.put(k_meshopt_format), w.put(std::uint8_t(quat_bits)), w.put(std::uint8_t(exp_bits)), w.put(std::uint8_t(0));
  w.put(std::uint32_t(n));
  for (int k = 0; k < 3; ++k) w.put(origin[k]);
  w.put(step);
  const std::size_t head = out.size();
  out.resize(head + ZSTD_compressBound(body.size()));
  const std::size_t z = ZSTD_compress(out.data() + head, out.size() - head, body.data(), body.size(), k_zstd_level);
  if (ZSTD_isError(z)) return make_error(ErrorCode::invalid_argument, std::string("zstd: ") + ZSTD_getErrorName(z));
  out.resize(head + z);
  return {};
}

} // namespace

Status encode_meshopt(std::span<const DifferentialPoint> dps, const BaselineBounds& bounds,
                      std::vector<std::uint8_t>& out) {
  if (dps.empty()) {
    out.push_back(k_meshopt_format);
    return {};
  }
  glm::vec3 origin = dps[0].position;
  for (const DifferentialPoint& dp : dps) origin = glm::min(origin, dp.position);
  // Half a step per axis: sqrt(3)/2 * step <= the bound (1% margin for float rounding).
  const double step = 0.99 * 2.0 * bounds.max_position_error / std::sqrt(3.0);
  int quat_bits = 9, exp_bits = 8;
  std::vector<DifferentialPoint> decoded(dps.size());
  std::vector<std::uint8_t> payload;
  for (;;) {
    if (Status s = build(dps, quat_bits, exp_bits, origin, step, payload); !s) return s;
    if (Status s = decode_meshopt(payload, 0.1, 1.0, decoded); !s) return s;
    CompareStats stats;
    compare_dps(dps, decoded, bounds.curvature_floor, stats);
    const bool frame_ok = stats.max_frame_degrees <= bounds.max_frame_degrees || quat_bits == 16;
    const bool curv_ok = stats.max_curvature_relative <= bounds.max_curvature_relative || exp_bits == 24;
    if (frame_ok && curv_ok) break;
    if (!frame_ok) ++quat_bits;
    if (!curv_ok) ++exp_bits;
  }
  out.insert(out.end(), payload.begin(), payload.end());
  return {};
}

Status decode_meshopt(std::span<const std::uint8_t> payload, double epsilon, double delta,
                      std::span<DifferentialPoint> out) {
  const std::size_t n = out.size();
  if (payload.empty()) return make_error(ErrorCode::truncated, "empty meshopt payload");
  if (payload[0] != k_meshopt_format)
    return make_error(ErrorCode::unsupported_version, "meshopt payload format " + std::to_string(payload[0]));
  if (n == 0) {
    if (payload.size() != 1) return make_error(ErrorCode::corrupt, "meshopt payload of an empty chunk has data");
    return {};
  }
  ByteReader r(payload.subspan(1));
  std::uint8_t quat_bits = 0, exp_bits = 0, zero = 0;
  std::uint32_t count = 0;
  glm::vec3 origin;
  double step = 0;
  r.get(quat_bits), r.get(exp_bits), r.get(zero), r.get(count);
  for (int k = 0; k < 3; ++k) r.get(origin[k]);
  r.get(step);
  if (r.failed()) return make_error(ErrorCode::truncated, "meshopt payload shorter than its header");
  if (quat_bits < 4 || quat_bits > 16 || exp_bits < 1 || exp_bits > 24 || zero != 0 || !(step > 0) ||
      !std::isfinite(step) || !std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin.z))
    return make_error(ErrorCode::corrupt, "meshopt payload header out of range");
  if (count != n)
    return make_error(ErrorCode::corrupt, "meshopt payload holds " + std::to_string(count) +
                                              " DPs, the chunk table says " + std::to_string(n));
  const std::span<const std::uint8_t> frame = payload.subspan(k_head);
  const unsigned long long claimed = ZSTD_getFrameContentSize(frame.data(), frame.size());
  if (claimed == ZSTD_CONTENTSIZE_ERROR || claimed == ZSTD_CONTENTSIZE_UNKNOWN)
    return make_error(ErrorCode::corrupt, "meshopt payload: not a zstd frame with a known size");
  if (claimed > streams_bound(n))
    return make_error(ErrorCode::out_of_range, "meshopt payload: zstd frame claims " + std::to_string(claimed) +
                                                   " bytes, more than " + std::to_string(n) + " DPs can need");
  if (ZSTD_findFrameCompressedSize(frame.data(), frame.size()) != frame.size())
    return make_error(ErrorCode::corrupt, "meshopt payload: bytes after the zstd frame, or a truncated frame");
  std::vector<std::uint8_t> body(claimed);
  const std::size_t got = ZSTD_decompress(body.data(), body.size(), frame.data(), frame.size());
  if (ZSTD_isError(got) || got != claimed)
    return make_error(ErrorCode::corrupt, std::string("meshopt payload: zstd: ") +
                                              (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short frame"));
  std::vector<std::int32_t> pos(n * 3);
  std::vector<std::uint8_t> quat(n * 8), curv(n * 8), colour(n * 8);
  void* streams[4] = {pos.data(), quat.data(), curv.data(), colour.data()};
  ByteReader b(body);
  for (int s = 0; s < 4; ++s) {
    std::uint32_t len = 0;
    std::span<const std::uint8_t> enc;
    if (!b.get(len) || !b.get_bytes(len, enc))
      return make_error(ErrorCode::truncated, "meshopt stream " + std::to_string(s) + " runs past its frame");
    if (meshopt_decodeVertexBuffer(streams[s], n, k_stream_sizes[s], enc.data(), enc.size()) != 0)
      return make_error(ErrorCode::corrupt, "meshopt stream " + std::to_string(s) + " is malformed");
  }
  if (b.remaining() != 0) return make_error(ErrorCode::corrupt, "meshopt payload has bytes after its streams");
  meshopt_decodeFilterQuat(quat.data(), n, 8);
  meshopt_decodeFilterExp(curv.data(), n * 2, 4);
  for (std::size_t i = 0; i < n; ++i) {
    DifferentialPoint& dp = out[i];
    dp = DifferentialPoint{};
    for (int k = 0; k < 3; ++k) dp.position[k] = float(double(origin[k]) + double(pos[i * 3 + k]) * step);
    // meshopt_decodeFilterQuat leaves 4 x int16 in [-32767, 32767]: a unit quaternion times 32767.
    std::int16_t qs[4];
    std::memcpy(qs, quat.data() + i * 8, 8);
    const float q[4] = {qs[0] / 32767.0f, qs[1] / 32767.0f, qs[2] / 32767.0f, qs[3] / 32767.0f};
    if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] < 0.25f)
      return make_error(ErrorCode::corrupt, "meshopt DP " + std::to_string(i) + ": not a unit quaternion");
    frame_of_quaternion(q, dp);
    float k[2];
    std::memcpy(k, curv.data() + i * 8, 8);
    dp.k_u = k[0], dp.k_v = k[1];
    if (std::fabs(dp.k_v) > std::fabs(dp.k_u)) dp.k_v = std::copysign(std::fabs(dp.k_u), dp.k_v);
    const std::uint8_t* c = colour.data() + i * 8;
    dp.diffuse = Rgb8{c[0], c[1], c[2]};
    dp.specular = Rgb8{c[3], c[4], c[5]};
    dp.lambda_u = half_width(dp.k_u, epsilon, delta);
    dp.lambda_v = half_width(dp.k_v, epsilon, delta);
    if (!is_finite(dp)) return make_error(ErrorCode::non_finite, "meshopt DP " + std::to_string(i) + " is not finite");
  }
  return {};
}

} // namespace dp
