// One client connection: owns its stream (plain TCP or TLS, stream.hpp), its
// buffers and its timers, and
// drives its session's state machine (session_machine.hpp) with what it reads;
// everything it does runs on its own strand, so it needs no locks. It lives as
// long as an operation holds a shared_ptr to it (shared_from_this).
#pragma once

#include "limits.hpp"
#include "request_handler.hpp"
#include "session_machine.hpp"
#include "stream.hpp"
#include "token_bucket.hpp"

#include <dp/protocol/frame.hpp>

#include <asio.hpp>

#include <array>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace dp::server {

class ConnectionManager;

class Connection : public std::enable_shared_from_this<Connection> {
public:
  using Log = std::function<void(const std::string&)>;

  // The socket's executor must be a strand: every handler runs on it. A TLS
  // stream handshakes before the session starts.
  Connection(Stream stream, std::uint64_t id, ConnectionManager& manager,
             const RequestHandler& handler, const Limits& limits, const Log& log);

  void start();
  // From any thread: tells the client why (an Error), then closes.
  void stop(protocol::Refusal code, std::string why);

private:
  using Clock = std::chrono::steady_clock;

  // One Chunk frame in a write: the piece itself stays in the store's mapping.
  struct PieceFrame {
    protocol::FrameEnvelope envelope;
    std::array<std::uint8_t, protocol::k_chunk_fields_bytes> fields{};
    std::span<const std::uint8_t> piece;
    bool last = false; // of its chunk
  };
  struct Batch {
    std::vector<SharedFrame> frames;
    std::deque<PieceFrame> pieces; // a deque: buffers point into its elements
    std::vector<asio::const_buffer> buffers;
    std::size_t bytes = 0;
    void clear();
  };

  void peek_first_byte();
  void handshake();
  void refuse_in_clear();
  void drain();
  void read();
  void on_read(std::error_code ec, std::size_t bytes);
  void apply(Reply& reply);
  void write();
  void add_chunk_pieces();
  void on_write(std::error_code ec, std::size_t bytes);
  // With a rate limit: false (and the write retried on rate_timer_) while the
  // session's token bucket is empty.
  bool rate_allows_write();
  std::size_t batch_limit() const;
  void begin_closing(std::string why);
  void close(const std::string& why);
  void arm_timer(Clock::time_point deadline);
  void on_timer(std::error_code ec);

  Stream stream_;
  asio::steady_timer timer_;
  asio::steady_timer rate_timer_; // the next write, when the token bucket is empty
  std::uint64_t id_;
  ConnectionManager& manager_;
  const Limits& limits_;
  const Log& log_;
  std::string peer_;
  SessionMachine machine_;
  std::deque<SharedFrame> pending_; // replies not yet in a write
  std::size_t pending_bytes_ = 0;
  bool read_paused_ = false; // until pending_ drains: a client that sends faster than it reads waits
  Batch batch_;                     // the write in flight
  bool writing_ = false;
  bool rate_waiting_ = false;          // rate_timer_ is armed
  std::optional<TokenBucket> bucket_; // with --rate
  std::optional<std::string> closing_; // why, once the session is ending
  bool closed_ = false;
  bool session_started_ = false; // after the TLS handshake, at once for plain TCP
  std::array<std::uint8_t, 512> scratch_{}; // a TLS port's peek at the first byte, and draining a refused client
  std::vector<std::uint8_t> clear_refusal_; // the Error a plain client on a TLS port gets in the clear
  Clock::time_point started_, last_activity_, close_deadline_;
};

} // namespace dp::server
