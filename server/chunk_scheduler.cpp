#include "chunk_scheduler.hpp"

#include <dp/camera.hpp>

#include <glm/geometric.hpp>

#include <algorithm>

namespace dp::server {

ChunkScheduler::ChunkScheduler(std::span<const ChunkInfo> chunks)
    : chunks_(chunks), sent_(chunks.size(), false), needed_(chunks.size(), false) {}

void ChunkScheduler::mark_held(std::span<const std::uint32_t> chunks) {
  for (std::uint32_t c : chunks)
    if (c < sent_.size() && !sent_[c]) {
      sent_[c] = true;
      ++sent_count_;
    }
}

void ChunkScheduler::set_view(const protocol::View& view) {
  SelectionParams params;
  params.sse_pixels = double(view.error_budget_pixels);
  selection_ = select_nodes(chunks_, view.camera, double(view.viewport_height), params);
  queue_.clear();
  cursor_ = 0;
  needed_remaining_ = 0;
  std::fill(needed_.begin(), needed_.end(), false);
  for (std::uint32_t c : selection_.fetch) {
    needed_[c] = true;
    if (sent_[c]) continue;
    queue_.push_back(c);
    ++needed_remaining_;
  }
  if (!(view.flags & protocol::k_view_prefetch)) return;
  // The rest, coarse to fine and nearest first: what the next views will
  // most likely need. The table is sorted by level.
  struct Ranked {
    std::uint16_t level;
    double distance;
    std::uint32_t chunk;
  };
  std::vector<Ranked> rest;
  for (std::uint32_t i = 0; i < chunks_.size(); ++i) {
    if (sent_[i] || needed_[i]) continue;
    const ChunkInfo& c = chunks_[i];
    const glm::dvec3 centre = 0.5 * (glm::dvec3(c.bounds_min) + glm::dvec3(c.bounds_max));
    rest.push_back({c.level, glm::length(centre - view.camera.eye), i});
  }
  std::sort(rest.begin(), rest.end(), [](const Ranked& a, const Ranked& b) {
    if (a.level != b.level) return a.level < b.level;
    if (a.distance != b.distance) return a.distance < b.distance;
    return a.chunk < b.chunk;
  });
  for (const Ranked& r : rest) queue_.push_back(r.chunk);
}

void ChunkScheduler::cancel(std::span<const std::uint32_t> chunks) {
  if (chunks.empty()) {
    queue_.clear();
    cursor_ = 0;
    needed_remaining_ = 0;
    return;
  }
  std::vector<bool> drop(chunks_.size(), false);
  for (std::uint32_t c : chunks)
    if (c < drop.size()) drop[c] = true;
  std::vector<std::uint32_t> kept;
  for (std::size_t i = cursor_; i < queue_.size(); ++i) {
    const std::uint32_t c = queue_[i];
    if (!drop[c]) kept.push_back(c);
    else if (needed_[c] && !sent_[c]) --needed_remaining_;
  }
  queue_ = std::move(kept);
  cursor_ = 0;
}

void ChunkScheduler::forget(std::span<const std::uint32_t> chunks) {
  for (std::uint32_t c : chunks)
    if (c < sent_.size() && sent_[c]) {
      sent_[c] = false;
      --sent_count_;
    }
}

std::optional<std::uint32_t> ChunkScheduler::next() {
  while (cursor_ < queue_.size()) {
    const std::uint32_t c = queue_[cursor_++];
    if (sent_[c]) continue;
    sent_[c] = true;
    ++sent_count_;
    ++handed_out_;
    if (needed_[c]) --needed_remaining_;
    return c;
  }
  return std::nullopt;
}

} // namespace dp::server
