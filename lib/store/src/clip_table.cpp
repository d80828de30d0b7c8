#include <dp/clip_table.hpp>

#include <dp/bytes.hpp>

#include <string>

namespace dp {
namespace {

// A varint (dp::get_varint) from [p, end), advancing p past it.
bool get_varint(const std::uint8_t*& p, const std::uint8_t* end, std::uint64_t& v) {
  std::size_t pos = 0;
  std::uint32_t value = 0;
  if (!dp::get_varint(std::span(p, end), pos, value)) return false;
  p += pos;
  v = value;
  return true;
}

bool valid_clip(std::uint8_t c0, std::uint8_t c1) {
  auto ok = [](std::uint8_t c) { return (c & 0xf) <= k_clip_steps && (c >> 4) <= k_clip_steps; };
  return ok(c0) && ok(c1) && (c0 | c1) != 0;
}

} // namespace

void append_clip_table(std::span<const ClipEntry> entries, std::vector<std::uint8_t>& out) {
  const std::size_t start = out.size();
  out.push_back(k_clip_table_version);
  put_varint(entries.size(), out);
  std::int64_t previous = -1;
  for (const ClipEntry& e : entries) {
    put_varint(std::uint64_t(std::int64_t(e.index) - previous - 1), out);
    out.push_back(e.clip[0]);
    out.push_back(e.clip[1]);
    previous = e.index;
  }
  const std::uint32_t length = std::uint32_t(out.size() - start + 4);
  for (int k = 0; k < 4; ++k) out.push_back(std::uint8_t(length >> (8 * k)));
}

void append_clip_table(std::span<const DifferentialPoint> dps, std::vector<std::uint8_t>& out) {
  std::vector<ClipEntry> entries;
  for (std::size_t i = 0; i < dps.size(); ++i)
    if (is_clipped(dps[i])) entries.push_back(ClipEntry{std::uint32_t(i), {dps[i].clip[0], dps[i].clip[1]}});
  append_clip_table(entries, out);
}

Result<std::size_t> read_clip_table(std::span<const std::uint8_t> payload, std::uint64_t dp_count,
                                    std::vector<ClipEntry>& entries) {
  entries.clear();
  if (payload.size() < k_clip_table_min_bytes)
    return make_error(ErrorCode::truncated, "payload of " + std::to_string(payload.size()) +
                                                " bytes has no room for its clip table");
  const std::uint8_t* tail = payload.data() + payload.size() - 4;
  const std::uint64_t length = std::uint64_t(tail[0]) | std::uint64_t(tail[1]) << 8 | std::uint64_t(tail[2]) << 16 |
                               std::uint64_t(tail[3]) << 24;
  if (length < k_clip_table_min_bytes || length > payload.size())
    return make_error(ErrorCode::corrupt, "clip table length " + std::to_string(length) + " does not fit a payload of " +
                                              std::to_string(payload.size()) + " bytes");
  const std::uint8_t* p = payload.data() + payload.size() - length;
  if (*p++ != k_clip_table_version)
    return make_error(ErrorCode::corrupt, "clip table version " + std::to_string(p[-1]) + ", this build reads " +
                                              std::to_string(k_clip_table_version));
  std::uint64_t count = 0;
  if (!get_varint(p, tail, count)) return make_error(ErrorCode::corrupt, "clip table count is damaged");
  // Each entry takes at least 3 bytes: a count beyond that is refused before reserving.
  if (count > dp_count || count * 3 > std::uint64_t(tail - p))
    return make_error(ErrorCode::corrupt, "clip table claims " + std::to_string(count) + " entries for a chunk of " +
                                              std::to_string(dp_count) + " DPs in " + std::to_string(length) + " bytes");
  entries.reserve(std::size_t(count));
  std::int64_t previous = -1;
  for (std::uint64_t k = 0; k < count; ++k) {
    std::uint64_t gap = 0;
    if (!get_varint(p, tail, gap) || tail - p < 2)
      return make_error(ErrorCode::corrupt, "clip table entry " + std::to_string(k) + " runs past the table");
    const std::uint64_t index = std::uint64_t(previous + 1) + gap;
    if (index >= dp_count)
      return make_error(ErrorCode::corrupt, "clip table entry " + std::to_string(k) + " names DP " +
                                                std::to_string(index) + " of " + std::to_string(dp_count));
    if (!valid_clip(p[0], p[1]))
      return make_error(ErrorCode::corrupt, "clip table entry " + std::to_string(k) + " has an invalid clip code");
    entries.push_back(ClipEntry{std::uint32_t(index), {p[0], p[1]}});
    p += 2;
    previous = std::int64_t(index);
  }
  if (p != tail)
    return make_error(ErrorCode::corrupt, "clip table has " + std::to_string(tail - p) + " bytes after its entries");
  return payload.size() - std::size_t(length);
}

void apply_clip_table(std::span<const ClipEntry> entries, std::span<DifferentialPoint> out) {
  for (DifferentialPoint& dp : out) dp.clip[0] = dp.clip[1] = 0;
  for (const ClipEntry& e : entries) out[e.index].clip[0] = e.clip[0], out[e.index].clip[1] = e.clip[1];
}

} // namespace dp
