// One session's protocol as a state machine over bytes, in the manner of
// Asio's HTTP server example: bytes in (cut into frames, decoded and answered
// by the RequestHandler), replies and the scheduler's chunk pieces out. It
// knows nothing of sockets or timers, so a test or a fuzzer drives it exactly
// as a Connection does; the Connection owns the socket and the write buffers.
#pragma once

#include "limits.hpp"
#include "request_handler.hpp"
#include "session.hpp"

#include <dp/protocol/frame.hpp>

#include <cstdint>
#include <span>
#include <variant>

namespace dp::server {

// One Chunk frame's worth of a chunk's payload, still in the store's mapping.
struct ChunkPiece {
  std::uint32_t chunk = 0;
  std::uint64_t total_bytes = 0, offset = 0;
  std::span<const std::uint8_t> bytes;
  bool last = false; // of its chunk
};
// A chunk that failed its checksum and was skipped (why, for the log).
struct DamagedChunk {
  Error error;
};
using Output = std::variant<std::monostate, SharedFrame, ChunkPiece, DamagedChunk>;

class SessionMachine {
public:
  SessionMachine(const RequestHandler& handler, const Limits& limits);

  // Where the next bytes read go, then how many arrived: every complete frame
  // is answered into `reply`, up to the first answer that ends the session.
  // Bytes after that are ignored.
  std::span<std::uint8_t> writable() { return reader_.writable(); }
  void received(std::size_t bytes, Reply& reply);

  // What goes out once the replies are written: a ViewDone frame, the next
  // piece of the chunk being sent, a damaged chunk that was skipped, or
  // nothing (no model open, or nothing queued). Never after the session ended.
  Output next_output();

  const Session& session() const { return session_; }
  Session& session() { return session_; }
  bool ended() const { return ended_; }

private:
  const RequestHandler& handler_;
  protocol::FrameAssembler reader_;
  Session session_;
  bool ended_ = false;
  std::optional<std::uint32_t> current_chunk_; // being sent piece by piece
  std::uint64_t current_offset_ = 0;
};

} // namespace dp::server
