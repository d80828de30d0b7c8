// The order in which one session's chunks go out, from the latest View:
// chunks the view needs first (inside the frustum, not facing away), largest
// on screen first; then, only when the view asks to prefetch, the culled ones,
// nearest first. A chunk is handed out at most once. Of a store with levels
// of detail the view needs the finest level; the coarser ones are sent on
// prefetch only, after everything else. No sockets here.
#pragma once

#include <dp/protocol/messages.hpp>
#include <dp/store.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace dp::server {

class ChunkScheduler {
public:
  explicit ChunkScheduler(std::span<const ChunkInfo> chunks);

  // Chunks the client already has (after a reconnect): never handed out.
  void mark_held(std::span<const std::uint32_t> chunks);
  // Re-orders everything not yet handed out.
  void set_view(const protocol::View& view);
  // Drops the listed chunks from the queue (all of it when empty); a later
  // View queues them again if it needs them.
  void cancel(std::span<const std::uint32_t> chunks);

  // The next chunk to send, now counted as sent; nothing when the queue is empty.
  std::optional<std::uint32_t> next();
  // Chunks the latest view needs that are still queued.
  std::uint32_t needed_remaining() const { return needed_remaining_; }
  std::uint32_t handed_out() const { return handed_out_; }
  bool all_handed_out() const { return handed_out_ + held_before_ == sent_.size(); }

private:
  std::span<const ChunkInfo> chunks_;
  std::vector<bool> sent_;        // handed out or held by the client
  std::vector<bool> needed_;      // by the latest view
  std::vector<std::uint32_t> queue_; // the order, next at queue_[cursor_]
  std::size_t cursor_ = 0;
  std::uint32_t needed_remaining_ = 0;
  std::uint32_t handed_out_ = 0, held_before_ = 0;
  std::uint16_t finest_level_ = 0;
};

} // namespace dp::server
