#include <dp/differential_point.hpp>
#include <dp/net/node_cache.hpp>

#include <algorithm>
#include <cmath>

namespace dp::net {

MemorySelection select_within(std::span<const ChunkInfo> nodes, const Camera& camera, double viewport_height,
                              float sse_pixels, std::uint64_t cut_budget_bytes) {
  auto select = [&](float sse) {
    SelectionParams params;
    params.sse_pixels = double(sse);
    return select_nodes(nodes, camera, viewport_height, params);
  };
  auto fits = [&](const Selection& s) {
    return cut_budget_bytes == 0 || s.dps * sizeof(DifferentialPoint) <= cut_budget_bytes;
  };
  MemorySelection out{select(sse_pixels), sse_pixels, true};
  if (fits(out.selection)) return out;
  // Grow the threshold until the cut fits (or nothing is refined), then bisect.
  double lo = sse_pixels, hi = sse_pixels;
  Selection at_hi;
  do {
    hi *= 4.0;
    at_hi = select(float(hi));
  } while (!fits(at_hi) && at_hi.cut.size() != at_hi.fetch.size() && hi < 1e30);
  if (!fits(at_hi)) return {std::move(at_hi), float(hi), false};
  for (int k = 0; k < 40 && hi - lo > 1e-6 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (fits(select(float(mid)))) hi = mid;
    else lo = mid;
  }
  float sse = float(hi);
  if (double(sse) < hi) sse = std::nextafter(sse, INFINITY);
  out.selection = select(sse);
  out.sse_pixels = sse;
  out.fits = fits(out.selection);
  return out;
}

NodeCache::NodeCache(std::span<const ChunkInfo> nodes, std::uint64_t budget_bytes, bool keep_payloads)
    : nodes_(nodes), budget_(budget_bytes), keep_payloads_(keep_payloads), held_(nodes.size(), false),
      last_drawn_(nodes.size(), 0) {}

std::uint64_t NodeCache::node_bytes(std::uint32_t node) const {
  const ChunkInfo& n = nodes_[node];
  return std::uint64_t(n.dp_count) * sizeof(DifferentialPoint) + (keep_payloads_ ? n.payload_bytes : 0);
}

bool NodeCache::below(std::uint32_t node, std::uint32_t ancestor) const {
  for (std::uint32_t i = nodes_[node].parent; i != k_no_parent; i = nodes_[i].parent)
    if (i == ancestor) return true;
  return false;
}

std::optional<std::vector<std::uint32_t>> NodeCache::make_room(std::uint32_t arriving, const Selection& selection,
                                                               const DrawSet& drawn) {
  const std::uint64_t need = node_bytes(arriving);
  if (budget_ == 0 || bytes_ + need <= budget_) return std::vector<std::uint32_t>{};
  if (need > budget_) return std::nullopt;
  std::vector<bool> in_cut(nodes_.size(), false), keep(nodes_.size(), false);
  for (std::uint32_t i : selection.cut) in_cut[i] = true;
  for (std::uint32_t i : drawn.nodes) keep[i] = !below(i, arriving);
  std::vector<std::uint32_t> candidates;
  for (std::uint32_t i = 0; i < nodes_.size(); ++i)
    if (held_[i] && !in_cut[i] && !keep[i]) candidates.push_back(i);
  // Least recently drawn first; among equals the finer (larger level) first,
  // since a coarser node is likelier to stand in again.
  std::sort(candidates.begin(), candidates.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (last_drawn_[a] != last_drawn_[b]) return last_drawn_[a] < last_drawn_[b];
    if (nodes_[a].level != nodes_[b].level) return nodes_[a].level > nodes_[b].level;
    return a < b;
  });
  std::uint64_t freed = 0;
  std::size_t n = 0;
  while (n < candidates.size() && bytes_ - freed + need > budget_) freed += node_bytes(candidates[n++]);
  if (bytes_ - freed + need > budget_) return std::nullopt;
  candidates.resize(n);
  for (std::uint32_t i : candidates) evict(i);
  evictions_ += n;
  return candidates;
}

void NodeCache::hold(std::uint32_t node) {
  if (held_[node]) return;
  held_[node] = true;
  bytes_ += node_bytes(node);
  max_bytes_ = std::max(max_bytes_, bytes_);
}

void NodeCache::evict(std::uint32_t node) {
  if (!held_[node]) return;
  held_[node] = false;
  bytes_ -= node_bytes(node);
}

void NodeCache::mark_drawn(const DrawSet& drawn, std::uint64_t frame) {
  for (std::uint32_t i : drawn.nodes) last_drawn_[i] = frame;
}

} // namespace dp::net
