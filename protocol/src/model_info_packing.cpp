#include "model_info_packing.hpp"

#include <dp/bytes.hpp>
#include <dp/store.hpp>

#include <zstd.h>

#include <new>
#include <stdexcept>
#include <string>

namespace dp::protocol::detail {
namespace {

constexpr int k_zstd_level = 6; // measured on a 326-node table: 10.4 KB; level 19 gains 2%
constexpr std::size_t k_prefix_bytes = 8; // u32 raw_bytes, u32 chunks

// Entry-major (one entry after the other) to field-byte-major, or back.
void transpose(std::span<const std::uint8_t> from, std::span<std::uint8_t> to, std::size_t n, bool pack) {
  const std::size_t e = k_chunk_entry_wire_bytes;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < e; ++k) {
      if (pack) to[k * n + i] = from[i * e + k];
      else to[i * e + k] = from[k * n + i];
    }
}

Error packing_error(ErrorCode code, const std::string& what) { return make_error(code, "model_info_packed: " + what); }

} // namespace

std::vector<std::uint8_t> pack_model_info(std::span<const std::uint8_t> raw, std::uint32_t chunks) {
  const std::size_t entries = std::size_t(chunks) * k_chunk_entry_wire_bytes;
  const std::size_t head = raw.size() - entries;
  std::vector<std::uint8_t> shuffled(raw.begin(), raw.end());
  transpose(raw.subspan(head), std::span(shuffled).subspan(head), chunks, true);
  std::vector<std::uint8_t> out;
  ByteWriter w(out);
  w.put(std::uint32_t(raw.size()));
  w.put(chunks);
  out.resize(k_prefix_bytes + ZSTD_compressBound(shuffled.size()));
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  if (!cctx) throw std::bad_alloc();
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_compressionLevel, k_zstd_level);
  // The frame's own checksum (4 bytes), so damage behind the wire's frame
  // checksum (a stored or relayed table) is named rather than decoded.
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, 1);
  const std::size_t n = ZSTD_compress2(cctx, out.data() + k_prefix_bytes, out.size() - k_prefix_bytes,
                                       shuffled.data(), shuffled.size());
  ZSTD_freeCCtx(cctx);
  // The bound always suffices; an error here is a broken zstd.
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(k_prefix_bytes + n);
  return out;
}

Result<std::vector<std::uint8_t>> unpack_model_info(std::span<const std::uint8_t> packed) {
  ByteReader r(packed);
  std::uint32_t raw_bytes = 0, chunks = 0;
  if (!r.get(raw_bytes) || !r.get(chunks))
    return packing_error(ErrorCode::truncated, "shorter than its " + std::to_string(k_prefix_bytes) + "-byte prefix");
  if (chunks > k_store_max_chunks)
    return packing_error(ErrorCode::too_large, std::to_string(chunks) + " chunks exceed the store limit");
  if (std::uint64_t(raw_bytes) > 1024 * std::uint64_t(packed.size()) + 65536)
    return packing_error(ErrorCode::too_large, "claims " + std::to_string(raw_bytes) + " bytes from " +
                                                   std::to_string(packed.size()));
  const std::size_t entries = std::size_t(chunks) * k_chunk_entry_wire_bytes;
  if (raw_bytes < entries)
    return packing_error(ErrorCode::corrupt, std::to_string(raw_bytes) + " bytes cannot hold " +
                                                 std::to_string(chunks) + " chunk entries");
  const std::span<const std::uint8_t> frame = packed.subspan(k_prefix_bytes);
  if (ZSTD_getFrameContentSize(frame.data(), frame.size()) != raw_bytes)
    return packing_error(ErrorCode::corrupt, "the zstd frame's content size is not raw_bytes");
  std::vector<std::uint8_t> shuffled(raw_bytes);
  const std::size_t n = ZSTD_decompress(shuffled.data(), shuffled.size(), frame.data(), frame.size());
  if (ZSTD_isError(n) || n != raw_bytes)
    return packing_error(ErrorCode::corrupt, ZSTD_isError(n) ? std::string("zstd: ") + ZSTD_getErrorName(n)
                                                              : "the zstd frame decodes to " + std::to_string(n) +
                                                                    " bytes, not " + std::to_string(raw_bytes));
  std::vector<std::uint8_t> raw(shuffled);
  const std::size_t head = raw_bytes - entries;
  transpose(std::span(shuffled).subspan(head), std::span(raw).subspan(head), chunks, false);
  return raw;
}

} // namespace dp::protocol::detail
