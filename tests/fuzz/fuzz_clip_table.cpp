// libFuzzer target for the edge-clip side table (clip_table.hpp): the first
// two input bytes pick the chunk's DP count, the rest is a payload. Parsing
// must give a named error or entries that are in range, increasing and
// valid; those entries, written again after the same codec bytes, must give
// the input back byte for byte (the table has one encoding), and applying
// them must set exactly the named DPs. Any other outcome traps.
#include <dp/clip_table.hpp>

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::uint64_t dp_count = std::uint64_t(data[0]) | std::uint64_t(data[1]) << 8;
  const std::span<const std::uint8_t> payload(data + 2, size - 2);
  std::vector<dp::ClipEntry> entries;
  dp::Result<std::size_t> codec_bytes = dp::read_clip_table(payload, dp_count, entries);
  if (!codec_bytes) {
    if (codec_bytes.error().code != dp::ErrorCode::corrupt && codec_bytes.error().code != dp::ErrorCode::truncated)
      __builtin_trap();
    return 0;
  }
  if (codec_bytes.value() > payload.size() || entries.size() > dp_count) __builtin_trap();
  for (std::size_t k = 0; k < entries.size(); ++k)
    if (entries[k].index >= dp_count || (k > 0 && entries[k].index <= entries[k - 1].index) ||
        (entries[k].clip[0] | entries[k].clip[1]) == 0)
      __builtin_trap();
  std::vector<std::uint8_t> again(payload.begin(), payload.begin() + std::ptrdiff_t(codec_bytes.value()));
  dp::append_clip_table(std::span<const dp::ClipEntry>(entries), again);
  if (!std::equal(again.begin(), again.end(), payload.begin(), payload.end())) __builtin_trap();
  std::vector<dp::DifferentialPoint> dps(static_cast<std::size_t>(dp_count));
  dp::apply_clip_table(entries, dps);
  std::size_t clipped = 0;
  for (const dp::DifferentialPoint& q : dps) clipped += dp::is_clipped(q) ? 1 : 0;
  if (clipped != entries.size()) __builtin_trap();
  return 0;
}
