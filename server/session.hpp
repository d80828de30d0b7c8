// One client's protocol state, apart from its socket: what it has opened,
// what it still needs and what it has been sent.
#pragma once

#include "catalog.hpp"
#include "chunk_scheduler.hpp"

#include <cstdint>
#include <optional>

namespace dp::server {

enum class Phase {
  awaiting_hello, // only Hello is accepted
  ready,          // ListModels, OpenModel
  open,           // a model is open (one per session): View, Cancel, ListModels
};

struct Session {
  Phase phase = Phase::awaiting_hello;
  const CatalogEntry* model = nullptr;
  std::optional<ChunkScheduler> scheduler;
  std::uint32_t piece_bytes = 0; // negotiated in Hello: fits the client's frame cap
  std::uint16_t client_minor = 0; // the protocol minor version of the client's Hello
  // The latest View's sequence while its ViewDone is still to be sent.
  std::optional<std::uint32_t> view_done_due;
  std::uint64_t chunks_sent = 0, bytes_sent = 0, bytes_received = 0;
};

} // namespace dp::server
