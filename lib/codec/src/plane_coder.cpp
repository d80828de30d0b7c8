#include "plane_coder.hpp"

#include <dp/bytes.hpp>

#include <zstd.h>

#include <cstring>
#include <memory>
#include <string>

namespace dp::detail {
namespace {

constexpr std::uint8_t k_escape = 255;
constexpr std::uint32_t k_max_zigzag = 2u * std::uint32_t(k_plane_max_residual);
constexpr std::size_t k_max_varint_bytes = 5; // 7 bits each: 35 >= 31
// The most bytes a value can take in a group's content: its plane byte and an escape.
constexpr std::size_t k_max_value_bytes = 1 + k_max_varint_bytes;

std::uint32_t zigzag(std::int32_t v) { return (std::uint32_t(v) << 1) ^ std::uint32_t(v >> 31); }
std::int32_t unzigzag(std::uint32_t z) { return std::int32_t(z >> 1) ^ -std::int32_t(z & 1u); }

// One compression and one decompression context per thread: a context
// allocates and initialises several hundred KB, far more than a chunk's work.
struct ZstdContexts {
  std::unique_ptr<ZSTD_CCtx, decltype(&ZSTD_freeCCtx)> c{ZSTD_createCCtx(), &ZSTD_freeCCtx};
  std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> d{ZSTD_createDCtx(), &ZSTD_freeDCtx};
  std::vector<std::uint8_t> content; // a group's planes and escapes
  std::vector<std::uint8_t> frame;   // a frame with its magic number put back
};

// Frames are stored without their 4-byte magic number (the payload format
// says what follows); the decoder puts it back.
constexpr std::size_t k_magic_bytes = 4;

ZstdContexts& contexts() {
  thread_local ZstdContexts ctx;
  return ctx;
}

Status group_error(ErrorCode code, std::size_t g, const std::string& what) {
  return make_error(code, "dpq plane group " + std::to_string(g) + ": " + what);
}

// Splits a group's decompressed content into its streams.
Status split_group(const std::uint8_t* content, std::size_t size, std::size_t count, const std::vector<int>& group,
                   std::span<std::vector<std::int32_t>* const> streams, std::size_t g) {
  std::size_t escape = count * group.size();
  for (std::size_t k = 0; k < group.size(); ++k) {
    std::vector<std::int32_t>& s = *streams[std::size_t(group[k])];
    s.resize(count);
    const std::uint8_t* plane = content + k * count;
    for (std::size_t i = 0; i < count; ++i) {
      std::uint32_t z = plane[i];
      if (z == k_escape) {
        std::uint32_t excess = 0;
        if (!get_varint(std::span(content, size), escape, excess) || excess > k_max_zigzag - k_escape)
          return group_error(ErrorCode::corrupt, g, "bad escape for value " + std::to_string(i));
        z = k_escape + excess;
      }
      s[i] = unzigzag(z);
    }
  }
  if (escape != size)
    return group_error(ErrorCode::corrupt, g, std::to_string(size - escape) + " bytes after the escapes");
  return {};
}

} // namespace

void encode_planes(std::span<const std::span<const std::int32_t>> streams, std::span<const std::vector<int>> groups,
                   int zstd_level, std::vector<std::uint8_t>& out) {
  ZstdContexts& ctx = contexts();
  std::vector<std::uint8_t> escapes;
  for (const std::vector<int>& group : groups) {
    std::vector<std::uint8_t>& content = ctx.content;
    content.clear();
    escapes.clear();
    for (int s : group)
      for (std::int32_t v : streams[std::size_t(s)]) {
        const std::uint32_t z = zigzag(v);
        if (z < k_escape) {
          content.push_back(std::uint8_t(z));
        } else {
          content.push_back(k_escape);
          put_varint(z - k_escape, escapes);
        }
      }
    content.insert(content.end(), escapes.begin(), escapes.end());
    std::vector<std::uint8_t>& frame = ctx.frame;
    frame.resize(ZSTD_compressBound(content.size()));
    ZSTD_CCtx_reset(ctx.c.get(), ZSTD_reset_session_and_parameters);
    ZSTD_CCtx_setParameter(ctx.c.get(), ZSTD_c_compressionLevel, zstd_level);
    ZSTD_CCtx_setParameter(ctx.c.get(), ZSTD_c_contentSizeFlag, 1);
    ZSTD_CCtx_setParameter(ctx.c.get(), ZSTD_c_checksumFlag, 0);
    ZSTD_CCtx_setParameter(ctx.c.get(), ZSTD_c_dictIDFlag, 0);
    // The bound holds every frame, so compression cannot fail on valid input.
    const std::size_t z = ZSTD_compress2(ctx.c.get(), frame.data(), frame.size(), content.data(), content.size());
    const std::uint32_t frame_bytes = ZSTD_isError(z) || z < k_magic_bytes ? 0 : std::uint32_t(z - k_magic_bytes);
    ByteWriter w(out);
    w.put(frame_bytes);
    w.put_bytes(std::span<const std::uint8_t>(frame.data() + k_magic_bytes, frame_bytes));
  }
}

Status decode_planes(std::span<const std::uint8_t> body, std::size_t count, std::span<const std::vector<int>> groups,
                     std::span<std::vector<std::int32_t>* const> streams, std::size_t& consumed) {
  ZstdContexts& ctx = contexts();
  ByteReader r(body);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::uint32_t frame_bytes = 0;
    std::span<const std::uint8_t> stored;
    if (!r.get(frame_bytes) || !r.get_bytes(frame_bytes, stored))
      return group_error(ErrorCode::truncated, g, "frame runs past the end of the payload");
    std::vector<std::uint8_t>& frame = ctx.frame;
    frame.resize(k_magic_bytes + stored.size());
    const std::uint32_t magic = ZSTD_MAGICNUMBER;
    std::memcpy(frame.data(), &magic, k_magic_bytes); // little-endian, as zstd writes it
    if (!stored.empty()) std::memcpy(frame.data() + k_magic_bytes, stored.data(), stored.size());
    const unsigned long long claimed = ZSTD_getFrameContentSize(frame.data(), frame.size());
    const std::size_t planes = count * groups[g].size();
    if (claimed == ZSTD_CONTENTSIZE_ERROR || claimed == ZSTD_CONTENTSIZE_UNKNOWN)
      return group_error(ErrorCode::corrupt, g, "not a zstd frame with a known size");
    if (claimed < planes || claimed > planes * k_max_value_bytes || ZSTD_findFrameCompressedSize(frame.data(), frame.size()) != frame.size())
      return group_error(ErrorCode::corrupt, g, "frame holds " + std::to_string(claimed) + " bytes for " +
                                                    std::to_string(planes) + " values");
    ctx.content.resize(std::size_t(claimed));
    const std::size_t got =
        ZSTD_decompressDCtx(ctx.d.get(), ctx.content.data(), ctx.content.size(), frame.data(), frame.size());
    if (ZSTD_isError(got) || got != claimed)
      return group_error(ErrorCode::corrupt, g,
                         std::string("zstd: ") + (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short frame"));
    if (Status s = split_group(ctx.content.data(), got, count, groups[g], streams, g); !s) return s;
  }
  consumed = body.size() - r.remaining();
  return {};
}

} // namespace dp::detail
