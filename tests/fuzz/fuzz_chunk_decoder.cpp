// libFuzzer target for the chunk decoders (raw, dpq, meshopt, dpq-fast: its
// zstd byte planes, payload format 4). Input: one byte codec selector (bit 7:
// a store 1.4 payload, ending with the clip side table; else 1.3, the codec's
// bytes alone), a 16-bit DP count (at most 4096), then the payload.
// A decoder may refuse the input; if dpq or meshopt accepts it, every DP must
// be finite and well formed (raw takes values as stored, by contract: its
// readers check is_finite()). Draco is left out: its decoder is third-party code.
#include <dp/clip_table.hpp>
#include <dp/codec.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  static const dp::Codec codecs[] = {dp::Codec::raw, dp::Codec::dpq, dp::Codec::meshopt, dp::Codec::dpq_fast};
  dp::StoreHeader header;
  header.codec = codecs[data[0] % 4];
  header.version_minor = (data[0] & 0x80) ? dp::k_clip_table_store_minor : std::uint16_t(dp::k_clip_table_store_minor - 1);
  header.epsilon = 0.1;
  header.delta = 0.05;
  if (dp::codec_has_dpq_params(header.codec)) header.dpq = dp::dpq_params_for(4.0);
  const std::size_t count = (std::size_t(data[1]) | std::size_t(data[2]) << 8) % 4097;
  std::vector<dp::DifferentialPoint> out(count);
  const dp::Status s = dp::decode_chunk_payload(header, std::span(data + 3, size - 3), out);
  if (s.ok() && header.codec != dp::Codec::raw) {
    for (const dp::DifferentialPoint& p : out) {
      if (!dp::is_finite(p)) std::abort();
      if (std::fabs(p.k_v) > std::fabs(p.k_u)) std::abort();
    }
  } else if (!s.ok() && s.error().message.empty()) {
    std::abort(); // every refusal names its reason
  }
  return 0;
}
