// hierarchy_store_contents (hierarchy.hpp): the levels flattened into one
// table, coarse to fine, each node one chunk encoded on its own thread.
#include "chunk_encoding.hpp"

#include <dp/hierarchy.hpp>
#include <dp/store_builder.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>

namespace dp {

std::uint64_t level_dp_count(const HierarchyLevel& level) {
  std::uint64_t n = 0;
  for (const HierarchyNode& node : level.nodes) n += node.dps.size();
  return n;
}

Result<StoreContents> hierarchy_store_contents(const Hierarchy& hierarchy, const std::string& model_name, Codec codec,
                                               const DpqErrorBounds& dpq_bounds, const ProgressFn& progress) {
  if (model_name.size() >= k_store_model_name_bytes)
    return make_error(ErrorCode::invalid_argument, "model name '" + model_name + "' is longer than 63 bytes");
  const auto& levels = hierarchy.levels;
  if (levels.empty() || levels.size() > k_store_max_levels)
    return make_error(ErrorCode::invalid_argument, "a hierarchy of " + std::to_string(levels.size()) + " levels");
  StoreContents contents;
  StoreHeader& h = contents.header;
  h.codec = codec;
  h.model_name = model_name;
  h.epsilon = levels.back().epsilon;
  h.delta = levels.back().delta;
  h.origin = hierarchy.origin;
  h.patch_count = hierarchy.patch_count;
  h.level_count = std::uint32_t(levels.size());
  // Table index of each level's first node; each node's first child.
  std::vector<std::uint32_t> level_first(levels.size() + 1, 0);
  for (std::size_t l = 0; l < levels.size(); ++l)
    level_first[l + 1] = level_first[l] + std::uint32_t(levels[l].nodes.size());
  std::vector<ChunkInfo> infos(level_first.back());
  std::vector<const HierarchyNode*> nodes(infos.size());
  bool any = false;
  for (std::size_t l = 0; l < levels.size(); ++l)
    for (std::size_t k = 0; k < levels[l].nodes.size(); ++k) {
      const HierarchyNode& n = levels[l].nodes[k];
      const std::uint32_t i = level_first[l] + std::uint32_t(k);
      nodes[i] = &n;
      ChunkInfo& c = infos[i];
      c.chunk_id = i;
      c.patch_id = n.patch_id;
      c.level = std::uint16_t(l);
      c.geometric_error = n.geometric_error;
      c.epsilon = levels[l].epsilon;
      c.delta = levels[l].delta;
      if (l > 0) {
        if (n.parent >= levels[l - 1].nodes.size())
          return make_error(ErrorCode::invalid_argument, "level " + std::to_string(l) + ": a node without its parent");
        c.parent = level_first[l - 1] + n.parent;
        ChunkInfo& p = infos[c.parent];
        if (p.child_count == 0) p.first_child = i;
        if (p.first_child + p.child_count != i)
          return make_error(ErrorCode::invalid_argument, "level " + std::to_string(l) + ": children not grouped by parent");
        ++p.child_count;
      }
      for (const DifferentialPoint& dp : n.dps) {
        h.bounds_min = any ? glm::min(h.bounds_min, glm::dvec3(dp.position)) : glm::dvec3(dp.position);
        h.bounds_max = any ? glm::max(h.bounds_max, glm::dvec3(dp.position)) : glm::dvec3(dp.position);
        any = true;
      }
      h.dp_count += n.dps.size();
    }
  if (codec_has_dpq_params(codec)) h.dpq = dpq_params_for(std::max(glm::length(h.bounds_max - h.bounds_min), 1e-30), dpq_bounds);
  contents.chunks = std::move(infos);
  const auto node_dps = [&](std::size_t i) { return std::span<const DifferentialPoint>(nodes[i]->dps); };
  if (Status s = builder_detail::encode_chunks(h, contents, node_dps, "node", progress); !s) return s.error();
  builder_detail::set_decoded_bounds(h, contents.chunks); // the decoded bounds replace the sampled ones
  h.chunk_count = std::uint32_t(contents.chunks.size());
  if (Status s = check_hierarchy(contents.chunks, h.level_count); !s) return s.error();
  return contents;
}

} // namespace dp
