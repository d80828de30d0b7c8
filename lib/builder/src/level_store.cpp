// One level of a hierarchy written as a single-level store (store_builder.hpp).
#include <dp/codec.hpp>
#include <dp/parallel.hpp>
#include <dp/store_builder.hpp>

#include <glm/common.hpp>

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
  std::vector<ChunkInfo> infos(chunks);
  std::vector<std::vector<std::uint8_t>> payloads(chunks);
  std::vector<Status> status(chunks);
  // Each patch on its own thread into its own slot: the file is the one-thread file.
  parallel_for(chunks, default_thread_count(), [&](std::size_t p) {
    infos[p].chunk_id = infos[p].patch_id = std::uint32_t(p);
    Result<std::vector<std::uint8_t>> e = encode_chunk_dps(h, dps[p], infos[p]);
    if (e) payloads[p] = std::move(e).value();
    else status[p] = e.error();
  });
  h.dp_count = 0;
  bool first = true;
  for (std::size_t p = 0; p < chunks; ++p) {
    if (!status[p]) return make_error(status[p].error().code, "patch " + std::to_string(p) + ": " + status[p].error().message);
    h.dp_count += infos[p].dp_count;
    if (infos[p].dp_count > 0) {
      h.bounds_min = first ? glm::dvec3(infos[p].bounds_min) : glm::min(h.bounds_min, glm::dvec3(infos[p].bounds_min));
      h.bounds_max = first ? glm::dvec3(infos[p].bounds_max) : glm::max(h.bounds_max, glm::dvec3(infos[p].bounds_max));
      first = false;
    }
    contents.chunks.push_back(infos[p]);
    contents.payloads.push_back(std::move(payloads[p]));
  }
  h.chunk_count = std::uint32_t(chunks);
  contents.note = view.note();
  return contents;
}

} // namespace dp
