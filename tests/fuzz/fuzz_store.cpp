// libFuzzer target for the store reader: open a store from bytes (StoreView
// over memory, as Store does over its mapping), verify every chunk and decode
// every chunk whose checksum holds. Nothing may crash or read out of bounds;
// a refusal names its reason; a decoded chunk holds exactly the DPs the table
// says, finite for the lossy codecs (raw takes values as stored, by contract).
//
// Random bytes almost never carry valid checksums, so when bit 0 of the first
// byte is set the target reseals the rest first: payload checksums for every
// table entry whose range lies inside the input, then the table's and the
// header's, at the offsets of store.hpp's format 1.1, so mutations reach the
// table checks and the decoders. Draco payloads are verified, not decoded:
// that decoder is third-party code (as in fuzz_chunk_decoder).
#include <dp/bytes.hpp>
#include <dp/codec.hpp>
#include <dp/store.hpp>

#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

constexpr std::size_t k_chunk_count_at = 20, k_table_checksum_at = 120, k_header_checksum_at = 248;
constexpr std::size_t k_entry_offset_at = 56, k_entry_bytes_at = 64, k_entry_checksum_at = 72;

std::uint64_t load64(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint64_t v = 0;
  std::memcpy(&v, b.data() + at, 8);
  return v;
}

void store64(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) { std::memcpy(b.data() + at, &v, 8); }

void reseal(std::vector<std::uint8_t>& b) {
  if (b.size() < dp::k_store_header_bytes) return;
  std::uint32_t count = 0;
  std::memcpy(&count, b.data() + k_chunk_count_at, 4);
  const std::size_t table = dp::k_store_header_bytes;
  const std::size_t entries = std::min<std::size_t>(count, (b.size() - table) / dp::k_store_chunk_entry_bytes);
  for (std::size_t i = 0; i < entries; ++i) {
    const std::size_t e = table + i * dp::k_store_chunk_entry_bytes;
    const std::uint64_t offset = load64(b, e + k_entry_offset_at), bytes = load64(b, e + k_entry_bytes_at);
    if (offset <= b.size() && bytes <= b.size() - offset)
      store64(b, e + k_entry_checksum_at, dp::checksum64(std::span(b).subspan(offset, bytes)));
  }
  store64(b, k_table_checksum_at,
          dp::checksum64(std::span(b).subspan(table, entries * dp::k_store_chunk_entry_bytes)));
  store64(b, k_header_checksum_at, dp::checksum64(std::span(b).subspan(0, k_header_checksum_at)));
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  if (data[0] & 1) reseal(bytes);
  const dp::Result<dp::StoreView> view = dp::StoreView::parse(bytes, "fuzz.dps");
  if (!view) {
    if (view.error().message.empty()) std::abort();
    return 0;
  }
  const dp::StoreView& v = view.value();
  std::vector<dp::DifferentialPoint> dps;
  for (std::size_t i = 0; i < v.chunks().size(); ++i) {
    if (v.header().codec == dp::Codec::draco) {
      (void)v.verify_chunk(i);
      continue;
    }
    const dp::Status s = dp::decode_chunk(v, i, dps);
    if (!s) {
      if (s.error().message.empty()) std::abort();
      continue;
    }
    if (dps.size() != v.chunks()[i].dp_count) std::abort();
    if (v.header().codec != dp::Codec::raw)
      for (const dp::DifferentialPoint& p : dps)
        if (!dp::is_finite(p)) std::abort();
  }
  return 0;
}
