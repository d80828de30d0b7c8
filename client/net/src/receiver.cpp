#include <dp/bytes.hpp>
#include <dp/codec.hpp>
#include <dp/net/receiver.hpp>
#include <dp/parallel.hpp>

#include <asio.hpp>
#include <asio/ssl.hpp>

#include <openssl/ssl.h>
#include <openssl/x509v3.h>

#include <deque>
#include <mutex>
#include <thread>

namespace dp::net {

using namespace protocol;
using Clock = std::chrono::steady_clock;

const char* receiver_state_name(ReceiverState state) {
  switch (state) {
  case ReceiverState::connecting: return "connecting";
  case ReceiverState::streaming: return "streaming";
  case ReceiverState::complete: return "complete";
  case ReceiverState::failed: return "failed";
  case ReceiverState::stopped: return "stopped";
  }
  return "unknown";
}

// Everything below runs on the network thread, except where a comment says
// otherwise; `mutex` guards what other threads read (info, error, stats).
struct Receiver::Impl {
  Impl(Receiver& receiver, ReceiverOptions opts)
      : owner(receiver), options(std::move(opts)), reader(options.max_frame_bytes, 256 * 1024),
        backoff(options.backoff_initial) {}

  // How a connection ended: whether trying again can help.
  enum class Loss { retry, fatal };

  // The TLS settings, once: trusted certificates, TLS 1.2 or later.
  Status make_tls_context() {
    tls_context.emplace(asio::ssl::context::tls_client);
    SSL_CTX_set_min_proto_version(tls_context->native_handle(), TLS1_2_VERSION);
    std::error_code ec;
    if (options.ca_file.empty()) tls_context->set_default_verify_paths(ec);
    else tls_context->load_verify_file(options.ca_file, ec);
    if (ec)
      return make_error(ErrorCode::io, "cannot load the trusted certificates" +
                                           (options.ca_file.empty() ? std::string() : " " + options.ca_file) + ": " +
                                           ec.message());
    tls_context->set_verify_mode(asio::ssl::verify_peer);
    return {};
  }

  void connect() {
    if (options.tls && !tls_context)
      if (Status s = make_tls_context(); !s) return lose(Loss::fatal, s.error().message);
    owner.state_ = ReceiverState::connecting;
    owner.queue_.notify();
    const std::uint64_t gen = ++generation;
    timer.expires_after(options.connect_timeout);
    timer.async_wait([this, gen](std::error_code ec) {
      if (!ec && gen == generation) lose(Loss::retry, "connecting timed out");
    });
    resolver.async_resolve(options.host, std::to_string(options.port),
                           [this, gen](std::error_code ec, asio::ip::tcp::resolver::results_type endpoints) {
                             if (gen != generation) return;
                             if (ec) return lose(Loss::retry, "cannot resolve " + options.host + ": " + ec.message());
                             asio::async_connect(socket, endpoints, [this, gen](std::error_code ec, const auto&) {
                               if (gen != generation) return;
                               if (ec) return lose(Loss::retry, "cannot connect: " + ec.message());
                               if (options.tls) return handshake(gen);
                               connected();
                             });
                           });
  }

  // Verifies the certificate's chain and that it names the host (an IP
  // address or a DNS name, as given); SNI carries the name.
  void handshake(std::uint64_t gen) {
    tls = std::make_shared<TlsStream>(socket, *tls_context);
    SSL* ssl = tls->native_handle();
    std::error_code not_ip;
    asio::ip::make_address(options.host, not_ip);
    if (not_ip) {
      SSL_set_tlsext_host_name(ssl, options.host.c_str());
      SSL_set1_host(ssl, options.host.c_str());
    } else {
      X509_VERIFY_PARAM_set1_ip_asc(SSL_get0_param(ssl), options.host.c_str());
    }
    tls->async_handshake(asio::ssl::stream_base::client, [this, gen, hold = tls](std::error_code ec) {
      if (gen != generation) return;
      if (!ec) return connected();
      std::string why = "TLS handshake with " + options.host + ":" + std::to_string(options.port) + " failed: " +
                        ec.message();
      const long verify = SSL_get_verify_result(hold->native_handle());
      if (verify != X509_V_OK) why += " (" + std::string(X509_verify_cert_error_string(verify)) + ")";
      // A certificate not trusted, or a peer that does not speak TLS, stays so: no retry.
      lose(ec.category() == asio::error::get_ssl_category() ? Loss::fatal : Loss::retry, why);
    });
  }

  // Reads and writes through TLS when the session has it.
  template <class Handler>
  void async_read_some(asio::mutable_buffer buffer, Handler&& handler) {
    if (tls) return tls->async_read_some(buffer, [hold = tls, h = std::forward<Handler>(handler)](
                                                     std::error_code ec, std::size_t n) mutable { h(ec, n); });
    socket.async_read_some(buffer, std::forward<Handler>(handler));
  }
  template <class Handler>
  void async_write(asio::const_buffer buffer, Handler&& handler) {
    if (tls) return asio::async_write(*tls, buffer, [hold = tls, h = std::forward<Handler>(handler)](
                                                        std::error_code ec, std::size_t n) mutable { h(ec, n); });
    asio::async_write(socket, buffer, std::forward<Handler>(handler));
  }

  void connected() {
    timer.cancel();
    std::error_code ignored;
    socket.set_option(asio::ip::tcp::no_delay(true), ignored);
    {
      std::lock_guard lock(mutex);
      ++stats.connections;
    }
    reader = FrameAssembler(options.max_frame_bytes, 256 * 1024);
    send(Hello{k_protocol_major, k_protocol_minor, options.max_frame_bytes, options.agent, options.token, {}});
    read(generation);
  }

  void read(std::uint64_t gen) {
    const std::span<std::uint8_t> space = reader.writable();
    async_read_some(asio::buffer(space.data(), space.size()), [this, gen](std::error_code ec, std::size_t n) {
      if (gen != generation) return;
      if (ec) return lose(Loss::retry, ec == asio::error::eof || ec == asio::ssl::error::stream_truncated
                                           ? "the server closed the connection"
                                           : "read error: " + ec.message());
      {
        std::lock_guard lock(mutex);
        stats.bytes_received += n;
      }
      reader.commit(n);
      for (;;) {
        Result<FrameScan> scan = reader.next();
        if (!scan) return lose(Loss::retry, "bad frame from the server: " + scan.error().describe());
        if (!scan.value().complete) break;
        Result<Message> message = decode_message(scan.value().frame);
        if (!message) return lose(Loss::retry, "bad message from the server: " + message.error().describe());
        handle(message.value());
        if (gen != generation) return; // the message ended this connection
      }
      read(gen);
    });
  }

  void send(const Message& message) {
    writes.push_back(encode(message));
    write_next(generation);
  }

  void write_next(std::uint64_t gen) {
    if (writing) return;
    if (writes.empty()) {
      if (close_when_written) close_socket();
      return;
    }
    writing = true;
    async_write(asio::buffer(writes.front()), [this, gen](std::error_code ec, std::size_t) {
      if (gen != generation) return; // close_socket() already reset the queue
      writing = false;
      if (ec) return lose(Loss::retry, "write error: " + ec.message());
      writes.pop_front();
      write_next(gen);
    });
  }

  void handle(const Message& message) {
    if (const auto* chunk = std::get_if<Chunk>(&message)) return on_chunk(*chunk);
    if (const auto* w = std::get_if<Welcome>(&message)) {
      if (w->version_major != k_protocol_major)
        return lose(Loss::fatal, "the server speaks protocol " + std::to_string(w->version_major));
      owner.server_minor_ = w->version_minor;
      std::vector<std::uint32_t> held_ids;
      for (std::uint32_t i = 0; i < held.size(); ++i)
        if (held[i]) held_ids.push_back(i);
      return send(OpenModel{options.model, std::move(held_ids)});
    }
    if (const auto* info = std::get_if<ModelInfo>(&message)) return on_model_info(*info);
    if (const auto* packed = std::get_if<PackedModelInfo>(&message)) return on_model_info(packed->info);
    if (const auto* done = std::get_if<ViewDone>(&message)) {
      // Recorded once the view's chunks still on the pool are decoded and queued.
      views_waiting.push_back({done->sequence, 0, 0, 0});
      {
        std::lock_guard lock(mutex);
        views_waiting.back().bytes_received = stats.bytes_received;
      }
      if (decoding == 0) record_views_done();
      return;
    }
    if (const auto* e = std::get_if<ErrorMessage>(&message)) {
      const std::string text = std::string("server error ") + refusal_name(e->code) + " (" +
                               std::to_string(std::uint16_t(e->code)) + "): " + e->text;
      const bool transient = e->code == Refusal::idle_timeout || e->code == Refusal::shutting_down ||
                             e->code == Refusal::too_many_sessions || e->code == Refusal::internal;
      return lose(transient ? Loss::retry : Loss::fatal, text);
    }
    if (const auto* bye = std::get_if<Bye>(&message)) return lose(Loss::retry, "the server said bye: " + bye->reason);
    lose(Loss::fatal, std::string("unexpected ") + message_type_name(message_type(message)) + " from the server");
  }

  void on_model_info(const ModelInfo& received) {
    {
      std::lock_guard lock(mutex);
      if (info && !(*info == received))
        return lose_locked(Loss::fatal, "the model changed on the server since the first connection");
      if (!info) {
        info = received;
        stats.seconds_to_model_info = seconds();
      }
    }
    held.resize(received.chunks.size(), false);
    open = true;
    failed_attempts = 0;
    backoff = options.backoff_initial;
    owner.state_ = ReceiverState::streaming;
    owner.queue_.notify();
    if (decoded_count == held.size() && !options.stay_open) return finish_complete();
    if (latest_view) send(*latest_view);
  }

  void on_chunk(const Chunk& c) {
    if (!open) return lose(Loss::fatal, "a chunk before the model was open");
    const ModelInfo& model = *info; // set before open, never changed after: read without the lock
    auto bad = [&](const std::string& what) { lose(Loss::retry, "chunk " + std::to_string(c.chunk) + ": " + what); };
    if (c.chunk >= model.chunks.size()) return bad("no such chunk in a table of " + std::to_string(model.chunks.size()));
    const ChunkInfo& table = model.chunks[c.chunk];
    if (held[c.chunk]) return bad("sent again, it is already held");
    if (c.total_bytes != table.payload_bytes)
      return bad(std::to_string(c.total_bytes) + " bytes, the table says " + std::to_string(table.payload_bytes));
    if (c.offset == 0 && !assembling) {
      assembling = c.chunk;
      assembly.clear();
    } else if (assembling != c.chunk || c.offset != assembly.size()) {
      return bad("piece at " + std::to_string(c.offset) + " out of order");
    }
    assembly.insert(assembly.end(), c.piece.begin(), c.piece.end());
    if (assembly.size() < c.total_bytes) return;
    assembling.reset();
    if (checksum64(assembly) != table.checksum) return bad("payload checksum mismatch");
    // Held from here (a reconnect does not ask for it again); decoded on the
    // pool, then counted back on this thread, so the chunks of a fast link
    // decode on every core while this thread keeps reading.
    held[c.chunk] = true;
    ++decoding;
    decode_on_pool(ReceivedChunk{c.chunk, c.level, table, {}, {}, arrivals++}, std::move(assembly));
    assembly = {};
  }

  // Runs on a pool thread; the result goes back to the network thread. The
  // work guard keeps the network thread's loop running until it is back.
  void decode_on_pool(ReceivedChunk received, std::vector<std::uint8_t> payload) {
    asio::post(decode_pool, [this, header = info->header, received = std::move(received), payload = std::move(payload),
                             guard = asio::make_work_guard(io)]() mutable {
      Status s = decode_chunk_payload(header, received.info, payload, received.dps);
      if (options.keep_payloads) received.payload = std::move(payload);
      asio::post(io, [this, s = std::move(s), received = std::move(received)]() mutable {
        on_decoded(std::move(s), std::move(received));
      });
    });
  }

  void on_decoded(Status s, ReceivedChunk received) {
    --decoding;
    if (!s) return lose(Loss::fatal, "chunk " + std::to_string(received.chunk) + ": " + s.error().describe());
    if (owner.state_ == ReceiverState::failed) return;
    ++decoded_count;
    {
      std::lock_guard lock(mutex);
      stats.payload_bytes += received.info.payload_bytes;
      stats.chunks_held = decoded_count;
      stats.dps_held += received.dps.size();
      if (!stats.seconds_to_first_chunk) stats.seconds_to_first_chunk = seconds();
    }
    owner.queue_.push(std::move(received));
    if (decoding == 0) record_views_done();
    if (decoded_count == held.size() && !options.stay_open) finish_complete();
  }

  void record_views_done() {
    if (views_waiting.empty()) return;
    {
      std::lock_guard lock(mutex);
      for (ViewDoneRecord& v : views_waiting) {
        v.chunks_held = decoded_count, v.seconds = seconds();
        stats.views_done.push_back(v);
      }
    }
    views_waiting.clear();
    owner.queue_.notify();
  }

  void finish_complete() {
    {
      std::lock_guard lock(mutex);
      stats.seconds_to_complete = seconds();
    }
    owner.state_ = ReceiverState::complete;
    owner.queue_.notify();
    say_bye("complete");
  }

  void say_bye(const std::string& reason) {
    timer.cancel();
    if (!socket.is_open()) return;
    close_when_written = true;
    send(Bye{reason});
  }

  void close_socket() {
    ++generation; // handlers still in flight for this socket see a new generation and stop
    std::error_code ignored;
    socket.shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
    socket.close(ignored);
    tls.reset(); // pending TLS operations hold it until they complete
    resolver.cancel();
    writes.clear();
    writing = false;
    close_when_written = false;
    open = false;
    assembling.reset();
  }

  void lose(Loss loss, const std::string& why) {
    std::lock_guard lock(mutex);
    lose_locked(loss, why);
  }

  void lose_locked(Loss loss, const std::string& why) {
    close_socket();
    timer.cancel();
    const ReceiverState state = owner.state_;
    if (stopping || state == ReceiverState::complete || state == ReceiverState::failed) return;
    if (loss == Loss::retry && options.reconnect && failed_attempts < options.max_reconnects) {
      ++failed_attempts;
      stats.losses.push_back(why);
      owner.state_ = ReceiverState::connecting;
      timer.expires_after(backoff);
      backoff = std::min(backoff * 2, options.backoff_max);
      timer.async_wait([this](std::error_code ec) {
        if (!ec && !stopping) connect();
      });
    } else {
      error = why;
      owner.state_ = ReceiverState::failed;
    }
    owner.queue_.notify();
  }

  double seconds() const { return std::chrono::duration<double>(Clock::now() - started).count(); }

  Receiver& owner;
  ReceiverOptions options;
  asio::io_context io;
  asio::ip::tcp::resolver resolver{io};
  asio::ip::tcp::socket socket{io};
  using TlsStream = asio::ssl::stream<asio::ip::tcp::socket&>;
  std::optional<asio::ssl::context> tls_context;
  std::shared_ptr<TlsStream> tls; // this connection's TLS over socket, when options.tls
  asio::steady_timer timer{io}; // connect timeout, then reconnect backoff
  std::thread thread;
  Clock::time_point started;
  FrameAssembler reader;
  std::deque<std::vector<std::uint8_t>> writes;
  bool writing = false, close_when_written = false, open = false, stopping = false;
  std::uint64_t generation = 0;
  std::optional<View> latest_view;
  std::vector<bool> held;          // verified: decoded, or being decoded on the pool
  std::uint32_t decoded_count = 0; // decoded and queued
  std::uint32_t decoding = 0;      // on the pool
  std::uint32_t arrivals = 0;      // chunks arrived whole, verified
  std::vector<ViewDoneRecord> views_waiting;
  std::optional<std::uint32_t> assembling;
  std::vector<std::uint8_t> assembly;
  int failed_attempts = 0;
  std::chrono::milliseconds backoff;

  mutable std::mutex mutex;
  std::optional<ModelInfo> info;
  std::string error;
  ReceiverStats stats;

  // Chunk decoding, one thread a core (DP_THREADS honoured). Declared last:
  // destroyed (joined) before the members its jobs use.
  asio::thread_pool decode_pool{default_thread_count()};
};

Receiver::Receiver(ReceiverOptions options) : impl_(std::make_unique<Impl>(*this, std::move(options))) {}

Receiver::~Receiver() { stop(); }

void Receiver::start() {
  Impl& s = *impl_;
  if (s.thread.joinable()) return;
  s.started = Clock::now();
  asio::post(s.io, [&s] { s.connect(); });
  s.thread = std::thread([&s] { s.io.run(); });
}

void Receiver::send_view(const View& view) {
  asio::post(impl_->io, [s = impl_.get(), view] {
    s->latest_view = view;
    if (s->open) s->send(view);
  });
}

void Receiver::forget(std::vector<std::uint32_t> chunks, bool tell_server) {
  asio::post(impl_->io, [s = impl_.get(), this, chunks = std::move(chunks), tell_server] {
    std::vector<std::uint32_t> forgotten;
    for (std::uint32_t c : chunks)
      if (c < s->held.size() && s->held[c]) {
        s->held[c] = false;
        --s->decoded_count;
        forgotten.push_back(c);
      }
    {
      std::lock_guard lock(s->mutex);
      s->stats.chunks_held = s->decoded_count;
      s->stats.chunks_dropped += forgotten.size();
    }
    // All of the list: a chunk forgotten earlier without telling is told now.
    if (tell_server && s->open && !chunks.empty() && server_takes_dropped()) s->send(Dropped{chunks});
  });
}

void Receiver::stop() {
  Impl& s = *impl_;
  if (!s.thread.joinable()) return;
  asio::post(s.io, [&s, this] {
    s.stopping = true;
    s.timer.cancel();
    if (s.open) s.say_bye("stopped");
    else s.close_socket();
    ReceiverState expected = ReceiverState::connecting;
    state_.compare_exchange_strong(expected, ReceiverState::stopped);
    expected = ReceiverState::streaming;
    state_.compare_exchange_strong(expected, ReceiverState::stopped);
    queue_.notify();
  });
  s.thread.join();
  s.decode_pool.join(); // decodes still running finish; their results are dropped with the loop stopped
}

std::string Receiver::error() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->error;
}

std::optional<ModelInfo> Receiver::model_info() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->info;
}

ReceiverStats Receiver::stats() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

} // namespace dp::net
