#include <dp/differential_point.hpp>
#include <dp/bytes.hpp>
#include <dp/codec_draco.hpp>
#include <dp/compare.hpp>

#include "curvature_code.hpp"

#include <draco/compression/decode.h>
#include <draco/compression/expert_encode.h>
#include <draco/point_cloud/point_cloud.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace dp {
namespace {

constexpr std::uint8_t k_draco_format = 1;

using detail::curvature_of_log;
using detail::log_curvature;

int bits_for(double range, double max_error) { // uniform quantizer: step = range / (2^b - 1), error step / 2
  if (!(range > 0)) return 1;
  const double levels = range / (2.0 * max_error) + 1.0;
  return std::clamp(int(std::ceil(std::log2(levels))), 1, 30);
}

struct Bits {
  int position, normal, dir_u, curvature;
};

Status build(std::span<const DifferentialPoint> dps, const Bits& bits, double floor, std::vector<std::uint8_t>& out) {
  draco::PointCloud pc;
  pc.set_num_points(std::uint32_t(dps.size()));
  const auto add = [&](draco::GeometryAttribute::Type type, int comps, draco::DataType dt, int bytes) {
    draco::GeometryAttribute ga;
    ga.Init(type, nullptr, std::uint8_t(comps), dt, false, comps * bytes, 0);
    return pc.AddAttribute(ga, true, std::uint32_t(dps.size()));
  };
  const int pos = add(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, 4);
  const int nrm = add(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32, 4);
  const int dir = add(draco::GeometryAttribute::GENERIC, 3, draco::DT_FLOAT32, 4);
  const int crv = add(draco::GeometryAttribute::GENERIC, 2, draco::DT_FLOAT32, 4);
  const int col = add(draco::GeometryAttribute::GENERIC, 6, draco::DT_UINT8, 1);
  for (std::uint32_t i = 0; i < dps.size(); ++i) {
    const DifferentialPoint& dp = dps[i];
    const draco::AttributeValueIndex v(i);
    pc.attribute(pos)->SetAttributeValue(v, &dp.position.x);
    pc.attribute(nrm)->SetAttributeValue(v, &dp.normal.x);
    pc.attribute(dir)->SetAttributeValue(v, &dp.dir_u.x);
    const float k[2] = {float(log_curvature(dp.k_u, floor)), float(log_curvature(dp.k_v, floor))};
    pc.attribute(crv)->SetAttributeValue(v, k);
    const std::uint8_t c[6] = {dp.diffuse.r, dp.diffuse.g, dp.diffuse.b, dp.specular.r, dp.specular.g, dp.specular.b};
    pc.attribute(col)->SetAttributeValue(v, c);
  }
  draco::ExpertEncoder encoder(pc);
  encoder.SetAttributeQuantization(pos, bits.position);
  encoder.SetAttributeQuantization(nrm, bits.normal);
  encoder.SetAttributeQuantization(dir, bits.dir_u);
  encoder.SetAttributeQuantization(crv, bits.curvature);
  encoder.SetSpeedOptions(0, 0);
  draco::EncoderBuffer buffer;
  const draco::Status st = encoder.EncodeToBuffer(&buffer);
  if (!st.ok()) return make_error(ErrorCode::invalid_argument, std::string("draco encoder: ") + st.error_msg());
  out.assign(1, k_draco_format);
  ByteWriter(out).put(floor);
  out.insert(out.end(), buffer.data(), buffer.data() + buffer.size());
  return {};
}

struct TrialErrors {
  double position = 0, frame = 0, curvature = 0, normal = 0;
};

} // namespace

BaselineBounds baseline_bounds_for(const StoreHeader& header) {
  const double diagonal = glm::length(header.bounds_max - header.bounds_min);
  const DpqErrorBounds defaults;
  BaselineBounds b;
  b.max_position_error = defaults.position_fraction * std::max(diagonal, 1e-30);
  b.max_frame_degrees = defaults.frame_degrees;
  b.max_curvature_relative = 0.01;
  b.curvature_floor = defaults.curvature_floor_fraction / std::max(diagonal, 1e-30);
  return b;
}

Status encode_draco(std::span<const DifferentialPoint> dps, const BaselineBounds& bounds,
                    std::vector<std::uint8_t>& out) {
  if (dps.empty()) {
    out.push_back(k_draco_format);
    return {};
  }
  glm::vec3 lo = dps[0].position, hi = lo;
  float klo = 0, khi = 0;
  for (const DifferentialPoint& dp : dps) {
    lo = glm::min(lo, dp.position), hi = glm::max(hi, dp.position);
    for (float k : {dp.k_u, dp.k_v}) {
      const float c = float(log_curvature(k, bounds.curvature_floor));
      klo = std::min(klo, c), khi = std::max(khi, c);
    }
  }
  const glm::vec3 e = hi - lo;
  const double frame_rad = bounds.max_frame_degrees * M_PI / 180.0;
  // Draco's max position error is half a step per axis; split the frame
  // budget evenly between tilt (normal) and twist (dir_u).
  Bits bits{bits_for(double(std::max({e.x, e.y, e.z})), bounds.max_position_error / std::sqrt(3.0)),
            std::clamp(int(std::ceil(std::log2(2.0 / (frame_rad / std::sqrt(2.0))))), 2, 30),
            bits_for(2.0, frame_rad / std::sqrt(2.0) / std::sqrt(3.0)),
            bits_for(double(khi - klo), 0.5 * std::log1p(bounds.max_curvature_relative) / std::log(detail::k_curvature_ratio))};
  std::vector<DifferentialPoint> decoded(dps.size());
  for (;;) {
    std::vector<std::uint8_t> payload;
    if (Status s = build(dps, bits, bounds.curvature_floor, payload); !s) return s;
    if (Status s = decode_draco(payload, 0.1, 1.0, decoded); !s) return s;
    CompareStats stats;
    compare_dps(dps, decoded, bounds.curvature_floor, stats);
    const bool pos_ok = stats.max_position_error <= bounds.max_position_error;
    const bool frame_ok = stats.max_frame_degrees <= bounds.max_frame_degrees;
    const bool curv_ok = stats.max_curvature_relative <= bounds.max_curvature_relative;
    if (pos_ok && frame_ok && curv_ok) {
      out.insert(out.end(), payload.begin(), payload.end());
      return {};
    }
    if (!pos_ok) ++bits.position;
    if (!frame_ok) ++bits.normal, ++bits.dir_u;
    if (!curv_ok) ++bits.curvature;
    // Draco quantizes to at most 30 bits; a chunk that still misses a bound there is refused
    // rather than stored looser than the baseline comparison promises.
    if (std::max({bits.position, bits.normal, bits.dir_u, bits.curvature}) > 30)
      return make_error(ErrorCode::invalid_argument,
                        "draco cannot meet the error bounds at 30 bits: position " + std::to_string(stats.max_position_error) +
                            ", frame " + std::to_string(stats.max_frame_degrees) + " degrees, curvature " +
                            std::to_string(stats.max_curvature_relative));
  }
}

Status decode_draco(std::span<const std::uint8_t> payload, double epsilon, double delta,
                    std::span<DifferentialPoint> out) {
  if (payload.empty()) return make_error(ErrorCode::truncated, "empty draco payload");
  if (payload[0] != k_draco_format)
    return make_error(ErrorCode::unsupported_version, "draco payload format " + std::to_string(payload[0]));
  if (out.empty()) {
    if (payload.size() != 1) return make_error(ErrorCode::corrupt, "draco payload of an empty chunk has data");
    return {};
  }
  constexpr std::size_t k_head = 1 + 8;
  if (payload.size() < k_head) return make_error(ErrorCode::truncated, "draco payload shorter than its header");
  double floor = 0;
  std::memcpy(&floor, payload.data() + 1, 8);
  if (!(floor > 1e-30) || !std::isfinite(floor))
    return make_error(ErrorCode::corrupt, "draco payload curvature floor " + std::to_string(floor));
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(payload.data() + k_head), payload.size() - k_head);
  draco::Decoder decoder;
  auto decoded = decoder.DecodePointCloudFromBuffer(&buffer);
  if (!decoded.ok())
    return make_error(ErrorCode::corrupt, std::string("draco decoder: ") + decoded.status().error_msg());
  const std::unique_ptr<draco::PointCloud> pc = std::move(decoded).value();
  if (pc->num_points() != out.size())
    return make_error(ErrorCode::corrupt, "draco payload holds " + std::to_string(pc->num_points()) +
                                              " points, the chunk table says " + std::to_string(out.size()));
  const draco::PointAttribute* pos = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  const draco::PointAttribute* nrm = pc->GetNamedAttribute(draco::GeometryAttribute::NORMAL);
  const draco::PointAttribute* dir = pc->GetNamedAttribute(draco::GeometryAttribute::GENERIC, 0);
  const draco::PointAttribute* crv = pc->GetNamedAttribute(draco::GeometryAttribute::GENERIC, 1);
  const draco::PointAttribute* col = pc->GetNamedAttribute(draco::GeometryAttribute::GENERIC, 2);
  const auto shaped = [](const draco::PointAttribute* a, int comps, draco::DataType dt) {
    return a && a->num_components() == comps && a->data_type() == dt;
  };
  if (!shaped(pos, 3, draco::DT_FLOAT32) || !shaped(nrm, 3, draco::DT_FLOAT32) || !shaped(dir, 3, draco::DT_FLOAT32) ||
      !shaped(crv, 2, draco::DT_FLOAT32) || !shaped(col, 6, draco::DT_UINT8))
    return make_error(ErrorCode::corrupt, "draco payload lacks the DP attributes");
  for (std::uint32_t i = 0; i < out.size(); ++i) {
    const draco::PointIndex p(i);
    DifferentialPoint& dp = out[i];
    dp = DifferentialPoint{};
    float n[3], u[3], k[2];
    std::uint8_t c[6];
    pos->GetMappedValue(p, &dp.position.x);
    nrm->GetMappedValue(p, n);
    dir->GetMappedValue(p, u);
    crv->GetMappedValue(p, k);
    col->GetMappedValue(p, c);
    const glm::dvec3 nd = glm::normalize(glm::dvec3(n[0], n[1], n[2]));
    glm::dvec3 ud(u[0], u[1], u[2]);
    ud = ud - nd * glm::dot(ud, nd);
    const double ul = glm::length(ud);
    if (!(ul > 1e-6) || !std::isfinite(ul)) return make_error(ErrorCode::corrupt, "draco DP " + std::to_string(i) + ": degenerate frame");
    ud /= ul;
    dp.normal = glm::vec3(nd);
    dp.dir_u = glm::vec3(ud);
    dp.dir_v = glm::vec3(glm::cross(nd, ud));
    dp.k_u = float(curvature_of_log(k[0], floor));
    dp.k_v = float(curvature_of_log(k[1], floor));
    if (std::fabs(dp.k_v) > std::fabs(dp.k_u)) dp.k_v = std::copysign(std::fabs(dp.k_u), dp.k_v);
    dp.lambda_u = half_width(dp.k_u, epsilon, delta);
    dp.lambda_v = half_width(dp.k_v, epsilon, delta);
    if (!is_finite(dp)) return make_error(ErrorCode::non_finite, "draco DP " + std::to_string(i) + " is not finite");
    dp.diffuse = Rgb8{c[0], c[1], c[2]};
    dp.specular = Rgb8{c[3], c[4], c[5]};
  }
  return {};
}

} // namespace dp
