// libFuzzer target for the store reader: open a store from bytes (StoreView
// over memory, as Store does over its mapping), verify every chunk and decode
// every chunk whose checksum holds. Nothing may crash or read out of bounds;
// a refusal names its reason; a decoded chunk holds exactly the DPs the table
// says, finite for the lossy codecs (raw takes values as stored, by contract).
//
// Random bytes almost never carry valid checksums, so when bit 0 of the first
// byte is set the target reseals the rest first: payload checksums for every
// table entry whose range lies inside the input, then the table's and the
// header's, at the offsets of store.hpp's formats 1.1 to 1.3 (the entry size
// as the header states it, 96 or 112), so mutations reach the table checks,
// the hierarchy's rules and the decoders. An accepted hierarchy is walked
// from its roots: every node is reached exactly once, on its level, and the
// levels' ranges hold every node. Draco payloads are verified, not decoded:
// that decoder is third-party code (as in fuzz_chunk_decoder). The index an
// HTTP reader parses from the first bytes (parse_store_index) is parsed too:
// it must succeed, with the same table, whenever the whole-file parse does.
#include <dp/bytes.hpp>
#include <dp/codec.hpp>
#include <dp/store.hpp>

#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

constexpr std::size_t k_chunk_count_at = 20, k_entry_size_at = 36, k_table_checksum_at = 120, k_header_checksum_at = 248;
constexpr std::size_t k_entry_offset_at = 56, k_entry_bytes_at = 64, k_entry_checksum_at = 72;

std::uint64_t load64(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint64_t v = 0;
  std::memcpy(&v, b.data() + at, 8);
  return v;
}

void store64(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) { std::memcpy(b.data() + at, &v, 8); }

void reseal(std::vector<std::uint8_t>& b) {
  if (b.size() < dp::k_store_header_bytes) return;
  std::uint32_t count = 0, stride = 0;
  std::memcpy(&count, b.data() + k_chunk_count_at, 4);
  std::memcpy(&stride, b.data() + k_entry_size_at, 4);
  if (stride != dp::k_store_chunk_entry_bytes_1_2) stride = dp::k_store_chunk_entry_bytes;
  const std::size_t table = dp::k_store_header_bytes;
  const std::size_t entries = std::min<std::size_t>(count, (b.size() - table) / stride);
  for (std::size_t i = 0; i < entries; ++i) {
    const std::size_t e = table + i * stride;
    const std::uint64_t offset = load64(b, e + k_entry_offset_at), bytes = load64(b, e + k_entry_bytes_at);
    if (offset <= b.size() && bytes <= b.size() - offset)
      store64(b, e + k_entry_checksum_at, dp::checksum64(std::span(b).subspan(offset, bytes)));
  }
  store64(b, k_table_checksum_at,
          dp::checksum64(std::span(b).subspan(table, entries * stride)));
  store64(b, k_header_checksum_at, dp::checksum64(std::span(b).subspan(0, k_header_checksum_at)));
}

// Walks the accepted hierarchy from its roots; aborts on a node reached
// twice, never, or on the wrong level, or a level range that misses a node.
void walk(const dp::StoreView& v) {
  const auto chunks = v.chunks();
  std::vector<std::uint8_t> seen(chunks.size(), 0);
  std::vector<std::uint32_t> stack;
  const dp::LevelRange roots = dp::level_range(chunks, 0);
  for (std::uint32_t i = roots.first; i < roots.end; ++i) stack.push_back(i);
  while (!stack.empty()) {
    const std::uint32_t i = stack.back();
    stack.pop_back();
    if (i >= chunks.size() || seen[i]++) std::abort();
    for (std::uint32_t k = 0; k < chunks[i].child_count; ++k) {
      const std::uint32_t c = chunks[i].first_child + k;
      if (c >= chunks.size() || chunks[c].level != chunks[i].level + 1 || chunks[c].parent != i) std::abort();
      stack.push_back(c);
    }
  }
  std::size_t in_levels = 0;
  for (std::uint32_t l = 0; l < v.header().level_count; ++l) {
    const dp::LevelRange r = dp::level_range(chunks, l);
    for (std::uint32_t i = r.first; i < r.end; ++i)
      if (chunks[i].level != l) std::abort();
    in_levels += r.end - r.first;
  }
  for (std::uint8_t s : seen)
    if (s != 1) std::abort();
  if (in_levels != chunks.size()) std::abort();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  if (data[0] & 1) reseal(bytes);
  const dp::Result<dp::StoreView> view = dp::StoreView::parse(bytes, "fuzz.dps");
  // The index an HTTP reader parses from the file's first bytes: a named
  // error, or the table of a whole-file parse whenever that one succeeds.
  const dp::Result<std::uint64_t> need = dp::store_index_bytes(bytes, "fuzz.dps");
  if (need && need.value() <= bytes.size()) {
    const dp::Result<dp::StoreIndex> index =
        dp::parse_store_index(std::span(bytes).first(need.value()), bytes.size(), "fuzz.dps");
    if (!index && index.error().message.empty()) std::abort();
    if (view && (!index || index.value().chunks.size() != view.value().chunks().size())) std::abort();
    if (index && index.value().payloads_end > bytes.size()) std::abort();
  } else if (view) {
    std::abort();
  }
  if (!view) {
    if (view.error().message.empty()) std::abort();
    return 0;
  }
  const dp::StoreView& v = view.value();
  walk(v);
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
