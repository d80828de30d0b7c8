// LAS 1.0 to 1.4 reader: the public header block, then uncompressed point
// records of formats 0 to 10 (X Y Z scaled and offset); LAZ refused.
#include <dp/mesh_io.hpp>
#include <dp/text_scan.hpp>

#include <cstring>
#include <type_traits>

namespace dp {
namespace {

using text::byte_error;

// A little-endian value of type T at byte at (in range: the caller checks).
template <class T>
T le(std::string_view b, std::size_t at) {
  using U = std::conditional_t<sizeof(T) == 2, std::uint16_t, std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
  std::uint64_t u = 0;
  for (std::size_t i = sizeof(T); i-- > 0;) u = (u << 8) | static_cast<unsigned char>(b[at + i]);
  const auto w = static_cast<U>(u);
  T v;
  std::memcpy(&v, &w, sizeof(T));
  return v;
}

// The smallest record length of each point format, from the LAS 1.4 specification.
constexpr std::uint16_t k_min_record[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

struct LasHeader {
  int minor = 0;
  std::uint32_t data_offset = 0;
  int format = 0;
  std::uint16_t record = 0;
  std::uint64_t count = 0;
  double scale[3] = {}, offset[3] = {};
};

Result<LasHeader> parse_las_header(std::string_view b, std::string_view source) {
  if (b.size() < 227 || b.substr(0, 4) != "LASF")
    return byte_error(b.substr(0, 4) == "LASF" ? ErrorCode::truncated : ErrorCode::bad_magic, source, 0,
                      b.substr(0, 4) == "LASF" ? "header shorter than 227 bytes" : "not a LAS file (no LASF signature)");
  LasHeader h;
  if (static_cast<unsigned char>(b[24]) != 1 || static_cast<unsigned char>(b[25]) > 4)
    return byte_error(ErrorCode::unsupported_version, source, 24,
                      "LAS version " + std::to_string(int(static_cast<unsigned char>(b[24]))) + "." +
                          std::to_string(int(static_cast<unsigned char>(b[25]))) + " (1.0 to 1.4 are read)");
  h.minor = static_cast<unsigned char>(b[25]);
  const std::uint16_t header_size = le<std::uint16_t>(b, 94);
  h.data_offset = le<std::uint32_t>(b, 96);
  const auto id = static_cast<unsigned char>(b[104]);
  if (id & 0xC0) return byte_error(ErrorCode::unsupported_version, source, 104, "LAZ (compressed) points: this build has no LASzip; decompress to .las first");
  if (id > 10) return byte_error(ErrorCode::unsupported_version, source, 104, "point data format " + std::to_string(id) + " (0 to 10 are read)");
  h.format = id;
  h.record = le<std::uint16_t>(b, 105);
  if (h.record < k_min_record[id])
    return byte_error(ErrorCode::corrupt, source, 105, "record length " + std::to_string(h.record) + " below format " + std::to_string(id) + "'s " + std::to_string(k_min_record[id]));
  h.count = le<std::uint32_t>(b, 107);
  if (h.minor >= 4 && header_size >= 375 && b.size() >= 255) {
    const auto wide = le<std::uint64_t>(b, 247);
    if (wide != 0) h.count = wide;
  }
  for (int k = 0; k < 3; ++k) {
    h.scale[k] = le<double>(b, 131 + 8 * static_cast<std::size_t>(k));
    h.offset[k] = le<double>(b, 155 + 8 * static_cast<std::size_t>(k));
    if (!std::isfinite(h.scale[k]) || h.scale[k] == 0 || !std::isfinite(h.offset[k]))
      return byte_error(ErrorCode::non_finite, source, 131, "scale or offset is zero or not finite");
  }
  if (header_size < 227 || h.data_offset < header_size || h.data_offset > b.size())
    return byte_error(ErrorCode::out_of_range, source, 96, "point data offset " + std::to_string(h.data_offset) + " outside the file");
  if (h.count > (b.size() - h.data_offset) / h.record)
    return byte_error(ErrorCode::truncated, source, 107, std::to_string(h.count) + " points promised, the file holds " +
                                                             std::to_string((b.size() - h.data_offset) / h.record));
  return h;
}

} // namespace

Result<PointSet> parse_las(std::string_view bytes, std::string_view source) {
  Result<LasHeader> hr = parse_las_header(bytes, source);
  if (!hr) return hr.error();
  const LasHeader& h = hr.value();
  PointSet set;
  set.positions.reserve(h.count);
  for (std::uint64_t i = 0; i < h.count; ++i) {
    const std::size_t at = h.data_offset + i * h.record;
    glm::dvec3 p;
    for (int k = 0; k < 3; ++k) p[k] = le<std::int32_t>(bytes, at + 4 * static_cast<std::size_t>(k)) * h.scale[k] + h.offset[k];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return byte_error(ErrorCode::non_finite, source, at, "point " + std::to_string(i) + " is not finite");
    set.positions.push_back(p);
  }
  if (set.positions.empty()) return make_error(ErrorCode::parse, std::string(source) + ": no points");
  return set;
}

} // namespace dp
