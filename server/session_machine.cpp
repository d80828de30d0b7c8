#include "session_machine.hpp"

#include <algorithm>

namespace dp::server {

using namespace protocol;

namespace {

// Client messages are small: a short read buffer, grown only for a large frame.
constexpr std::size_t k_read_size = 16 * 1024;

} // namespace

SessionMachine::SessionMachine(const RequestHandler& handler, const Limits& limits)
    : handler_(handler), reader_(limits.max_frame_bytes, k_read_size) {}

void SessionMachine::received(std::size_t bytes, Reply& reply) {
  if (ended_) return;
  session_.bytes_received += bytes;
  reader_.commit(bytes);
  while (!reply.end) {
    Result<FrameScan> scan = reader_.next();
    if (!scan) {
      handler_.bad_frame(scan.error(), reply);
    } else if (!scan.value().complete) {
      break;
    } else if (Result<Message> message = decode_message(scan.value().frame); !message) {
      handler_.bad_frame(message.error(), reply);
    } else {
      handler_.handle(session_, message.value(), reply);
    }
  }
  ended_ = reply.end.has_value();
}

Output SessionMachine::next_output() {
  if (ended_ || session_.phase != Phase::open) return {};
  ChunkScheduler& scheduler = *session_.scheduler;
  if (!current_chunk_) {
    if (session_.view_done_due && scheduler.needed_remaining() == 0) {
      const std::uint32_t sequence = *session_.view_done_due;
      session_.view_done_due.reset();
      return make_frame(ViewDone{sequence, scheduler.handed_out()});
    }
    current_chunk_ = scheduler.next();
    if (!current_chunk_) return {};
    current_offset_ = 0;
    // A damaged chunk is not sent: the client would only find the mismatch
    // after receiving it all, and retry forever. The rest of the model still
    // streams; the client sees the chunk never arrive.
    if (Status intact = session_.model->chunk_intact(*current_chunk_); !intact) {
      current_chunk_.reset();
      return DamagedChunk{intact.error()};
    }
  }
  const std::span<const std::uint8_t> payload = session_.model->payload(*current_chunk_);
  ChunkPiece piece;
  piece.chunk = *current_chunk_;
  piece.total_bytes = payload.size();
  piece.offset = current_offset_;
  piece.bytes = payload.subspan(current_offset_, std::min<std::uint64_t>(session_.piece_bytes, payload.size() - current_offset_));
  current_offset_ += piece.bytes.size();
  if (current_offset_ == payload.size()) {
    piece.last = true;
    current_chunk_.reset();
  }
  return piece;
}

} // namespace dp::server
