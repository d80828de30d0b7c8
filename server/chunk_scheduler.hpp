// The order in which one session's nodes go out, from the latest View: the
// nodes dp::select_nodes passes through for the View's camera, viewport
// height and error budget (error_budget_pixels), in its fetch order (coarse
// to fine, largest projected error first); then, only when the View asks to
// prefetch, every other node, coarse levels first and nearest first within a
// level. A node is handed out at most once, unless the client says it dropped
// it (forget): then a later View that needs it queues it again. No sockets here.
#pragma once

#include <dp/lod_select.hpp>
#include <dp/protocol/messages.hpp>
#include <dp/store.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace dp::server {

class ChunkScheduler {
public:
  // chunks: a valid hierarchy (check_hierarchy), as a ModelInfo carries it.
  explicit ChunkScheduler(std::span<const ChunkInfo> chunks);

  // Chunks the client already has (after a reconnect): never handed out.
  void mark_held(std::span<const std::uint32_t> chunks);
  // Selects for the view and re-orders everything not yet handed out.
  void set_view(const protocol::View& view);
  // Drops the listed chunks from the queue (all of it when empty); a later
  // View queues them again if it needs them.
  void cancel(std::span<const std::uint32_t> chunks);
  // The client no longer holds these (it evicted them): they count as never
  // sent, so the next View that needs them queues them again. Ids outside the
  // table, or never sent, are ignored.
  void forget(std::span<const std::uint32_t> chunks);

  // The next chunk to send, now counted as sent; nothing when the queue is empty.
  std::optional<std::uint32_t> next();
  // Nodes of the latest view's fetch set that are still queued.
  std::uint32_t needed_remaining() const { return needed_remaining_; }
  std::uint32_t handed_out() const { return handed_out_; }
  bool all_handed_out() const { return sent_count_ == sent_.size(); }
  // Whether the chunk counts as sent (or held by the client); false out of the table.
  bool sent(std::uint32_t chunk) const { return chunk < sent_.size() && sent_[chunk]; }
  // The latest view's selection (empty before the first View).
  const Selection& selection() const { return selection_; }

private:
  std::span<const ChunkInfo> chunks_;
  std::vector<bool> sent_;        // handed out or held by the client
  std::vector<bool> needed_;      // in the latest view's fetch set
  std::vector<std::uint32_t> queue_; // the order, next at queue_[cursor_]
  std::size_t cursor_ = 0;
  std::uint32_t needed_remaining_ = 0;
  std::uint32_t handed_out_ = 0;
  std::size_t sent_count_ = 0;
  Selection selection_;
};

} // namespace dp::server
