// The client's network side, without any GL: a thread that connects to a
// dpserve, negotiates, opens one model, sends the latest View, receives chunk
// pieces, verifies each chunk against the ModelInfo checksum, decodes it and
// queues it for the render loop. With reconnect on, a lost connection is
// retried with exponential backoff and asks only for the chunks still missing.
// With tls on, the connection is TLS, the server's certificate verified
// against ca_file (or the system's trust store) and for the host name.
#pragma once

#include <dp/net/chunk_queue.hpp>
#include <dp/net/source.hpp>
#include <dp/protocol/messages.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace dp::net {

struct ReceiverOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 7117;
  std::string model;
  std::string agent = "dpstream-receiver";
  std::uint32_t max_frame_bytes = 16u << 20; // largest frame accepted (the ModelInfo of a big store)
  bool keep_payloads = false;                 // keep each chunk's encoded payload (to write a copy of the store)
  bool reconnect = false;
  // Keep the session open once every chunk is held (no Bye, state stays
  // streaming): a client that may evict chunks and need them again.
  bool stay_open = false;
  int max_reconnects = 8; // consecutive failed attempts before giving up
  std::chrono::milliseconds backoff_initial{100}, backoff_max{3000};
  std::chrono::milliseconds connect_timeout{5000};
  bool tls = false;
  std::string ca_file; // with tls: PEM certificates to trust; empty: the system's
  std::string token;   // access token sent in Hello (empty: none); never logged
};

class Receiver final : public Source {
public:
  explicit Receiver(ReceiverOptions options);
  ~Receiver() override; // stop()
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  void start() override;
  // From any thread: the latest View wins; it is sent as soon as the model is
  // open, and again after a reconnect.
  void send_view(const protocol::View& view) override;
  // From any thread: the caller no longer holds these chunks (it evicted
  // them): they are not held any more (a reconnect asks for them again) and,
  // when tell_server and the server speaks protocol 4.1, a Dropped message
  // lists them all (also ones forgotten before without telling), so a later
  // View that needs them gets them again.
  void forget(std::vector<std::uint32_t> chunks, bool tell_server);
  // Whether the session's server accepts Dropped (Welcome minor >= 1).
  bool server_takes_dropped() const { return server_minor_.load() >= protocol::k_dropped_minor; }
  // Sends Bye if connected, closes, joins the network thread.
  void stop() override;

  ChunkQueue& chunks() override { return queue_; }
  ReceiverState state() const override { return state_.load(); }
  std::string error() const override;
  std::optional<protocol::ModelInfo> model_info() const override;
  ReceiverStats stats() const override;

private:
  struct Impl;
  ChunkQueue queue_;
  std::atomic<ReceiverState> state_{ReceiverState::connecting};
  std::atomic<std::uint16_t> server_minor_{0};
  std::unique_ptr<Impl> impl_;
};

} // namespace dp::net
