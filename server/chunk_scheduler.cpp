#include "chunk_scheduler.hpp"

#include <dp/camera.hpp>

#include <glm/geometric.hpp>

#include <algorithm>

namespace dp::server {

ChunkScheduler::ChunkScheduler(std::span<const ChunkInfo> chunks)
    : chunks_(chunks), sent_(chunks.size(), false), needed_(chunks.size(), false),
      finest_level_(chunks.empty() ? 0 : chunks.back().level) {}

void ChunkScheduler::mark_held(std::span<const std::uint32_t> chunks) {
  for (std::uint32_t c : chunks)
    if (c < sent_.size() && !sent_[c]) {
      sent_[c] = true;
      ++held_before_;
    }
}

void ChunkScheduler::set_view(const protocol::View& view) {
  const Camera& camera = view.camera;
  const Frustum frustum = make_frustum(camera);
  struct Ranked {
    std::uint32_t chunk;
    bool needed;
    double key; // larger first
  };
  std::vector<Ranked> ranked;
  for (std::uint32_t i = 0; i < chunks_.size(); ++i) {
    if (sent_[i]) continue;
    const ChunkInfo& c = chunks_[i];
    const glm::dvec3 lo(c.bounds_min), hi(c.bounds_max);
    // Of a hierarchy the finest level is what the view needs (the coarser
    // levels follow on prefetch); the table is sorted by level.
    const bool needed = c.level == finest_level_ && !box_outside_frustum(frustum, lo, hi) &&
                        !cone_faces_away(lo, hi, glm::dvec3(c.cone_axis), c.cone_cos, camera.eye);
    if (needed)
      ranked.push_back({i, true, projected_radius_pixels(camera, lo, hi, view.viewport_height)});
    else if (view.flags & protocol::k_view_prefetch)
      ranked.push_back({i, false, -glm::length(0.5 * (lo + hi) - camera.eye)});
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const Ranked& a, const Ranked& b) {
    if (a.needed != b.needed) return a.needed;
    return a.key > b.key;
  });
  queue_.clear();
  cursor_ = 0;
  needed_remaining_ = 0;
  std::fill(needed_.begin(), needed_.end(), false);
  for (const Ranked& r : ranked) {
    queue_.push_back(r.chunk);
    needed_[r.chunk] = r.needed;
    needed_remaining_ += r.needed;
  }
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
    else if (needed_[c]) --needed_remaining_;
  }
  queue_ = std::move(kept);
  cursor_ = 0;
}

std::optional<std::uint32_t> ChunkScheduler::next() {
  while (cursor_ < queue_.size()) {
    const std::uint32_t c = queue_[cursor_++];
    if (sent_[c]) continue;
    sent_[c] = true;
    ++handed_out_;
    if (needed_[c]) --needed_remaining_;
    return c;
  }
  return std::nullopt;
}

} // namespace dp::server
