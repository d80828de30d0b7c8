#include <dp/differential_point.hpp>
#include <dp/codec_raw.hpp>

#include <cstring>
#include <string>

namespace dp {
namespace {

void put_floats(std::uint8_t*& p, const float* f, int n) {
  std::memcpy(p, f, sizeof(float) * std::size_t(n));
  p += sizeof(float) * std::size_t(n);
}

void get_floats(const std::uint8_t*& p, float* f, int n) {
  std::memcpy(f, p, sizeof(float) * std::size_t(n));
  p += sizeof(float) * std::size_t(n);
}

} // namespace

void encode_raw(std::span<const DifferentialPoint> dps, std::vector<std::uint8_t>& out) {
  const std::size_t start = out.size();
  out.resize(start + dps.size() * k_raw_dp_bytes);
  std::uint8_t* p = out.data() + start;
  for (const DifferentialPoint& dp : dps) {
    *p++ = dp.diffuse.r, *p++ = dp.diffuse.g, *p++ = dp.diffuse.b;
    *p++ = dp.specular.r, *p++ = dp.specular.g, *p++ = dp.specular.b;
    put_floats(p, &dp.position.x, 3);
    put_floats(p, &dp.dir_u.x, 3);
    put_floats(p, &dp.dir_v.x, 3);
    put_floats(p, &dp.normal.x, 3);
    put_floats(p, &dp.k_u, 2);
  }
}

Status decode_raw(std::span<const std::uint8_t> payload, double epsilon, double delta,
                  std::span<DifferentialPoint> out) {
  const std::size_t need = out.size() * k_raw_dp_bytes;
  if (payload.size() != need)
    return make_error(payload.size() < need ? ErrorCode::truncated : ErrorCode::out_of_range,
                      "raw payload holds " + std::to_string(payload.size()) + " bytes, " +
                          std::to_string(out.size()) + " DPs need " + std::to_string(need));
  const std::uint8_t* p = payload.data();
  for (DifferentialPoint& dp : out) {
    dp = DifferentialPoint{};
    dp.diffuse = Rgb8{p[0], p[1], p[2]};
    dp.specular = Rgb8{p[3], p[4], p[5]};
    p += 6;
    get_floats(p, &dp.position.x, 3);
    get_floats(p, &dp.dir_u.x, 3);
    get_floats(p, &dp.dir_v.x, 3);
    get_floats(p, &dp.normal.x, 3);
    get_floats(p, &dp.k_u, 2);
    dp.lambda_u = half_width(dp.k_u, epsilon, delta);
    dp.lambda_v = half_width(dp.k_v, epsilon, delta);
  }
  return {};
}

} // namespace dp
