// One level of a hierarchy written as a single-level store (store_builder.hpp).
#include "chunk_encoding.hpp"

#include <dp/codec.hpp>
#include <dp/store_builder.hpp>

#include <string>

namespace dp {

namespace {

// The level's DPs grouped by patch: dps[p] holds patch p's nodes in table order.
Result<std::vector<std::vector<DifferentialPoint>>> dps_by_patch(const StoreView& view, LevelRange r) {
  std::vector<std::vector<DifferentialPoint>> dps(std::max<std::uint32_t>(view.header().patch_count, 1));
  std::vector<DifferentialPoint> node;
  for (std::uint32_t i = r.first; i < r.end; ++i) {
    const ChunkInfo& c = view.chunks()[i];
    if (c.patch_id >= dps.size())
      return make_error(ErrorCode::invalid_argument, "node " + std::to_string(i) + ": patch " +
                                                         std::to_string(c.patch_id) + " of " +
                                                         std::to_string(dps.size()) + " patches");
    if (Status s = decode_chunk(view, i, node); !s) return s.error();
    dps[c.patch_id].insert(dps[c.patch_id].end(), node.begin(), node.end());
  }
  return dps;
}

} // namespace

Result<StoreContents> level_store_contents(const StoreView& view, std::uint32_t level) {
  const StoreHeader& source = view.header();
  if (level >= source.level_count)
    return make_error(ErrorCode::invalid_argument, "level " + std::to_string(level) + " of a store with " +
                                                       std::to_string(source.level_count) + " levels");
  const LevelRange r = level_range(view.chunks(), level);
  Result<std::vector<std::vector<DifferentialPoint>>> grouped = dps_by_patch(view, r);
  if (!grouped) return grouped.error();
  const std::vector<std::vector<DifferentialPoint>>& dps = grouped.value();
  StoreContents contents;
  StoreHeader& h = contents.header;
  h = source;
  h.level_count = 1;
  if (r.end > r.first) {
    h.epsilon = view.chunks()[r.first].epsilon;
    h.delta = view.chunks()[r.first].delta;
  }
  const std::size_t chunks = dps.size();
  contents.chunks.resize(chunks);
  for (std::size_t p = 0; p < chunks; ++p) contents.chunks[p].chunk_id = contents.chunks[p].patch_id = std::uint32_t(p);
  const auto patch_dps = [&](std::size_t p) { return std::span<const DifferentialPoint>(dps[p]); };
  if (Status s = builder_detail::encode_chunks(h, contents, patch_dps, "patch"); !s) return s.error();
  h.dp_count = 0;
  for (const ChunkInfo& c : contents.chunks) h.dp_count += c.dp_count;
  builder_detail::set_decoded_bounds(h, contents.chunks);
  h.chunk_count = std::uint32_t(chunks);
  contents.note = view.note();
  return contents;
}

} // namespace dp
