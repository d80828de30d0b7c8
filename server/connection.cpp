#include "connection.hpp"

#include "connection_manager.hpp"

#include <cstdio>

namespace dp::server {

using namespace protocol;

namespace {

std::string endpoint_text(const asio::ip::tcp::socket& socket) {
  std::error_code ec;
  const asio::ip::tcp::endpoint e = socket.remote_endpoint(ec);
  if (ec) return "unknown";
  return e.address().to_string() + ":" + std::to_string(e.port());
}

} // namespace

void Connection::Batch::clear() {
  frames.clear();
  pieces.clear();
  buffers.clear();
  bytes = 0;
}

Connection::Connection(Stream stream, std::uint64_t id, ConnectionManager& manager,
                       const RequestHandler& handler, const Limits& limits, const Log& log)
    : stream_(std::move(stream)), timer_(stream_.socket().get_executor()),
      rate_timer_(stream_.socket().get_executor()), id_(id), manager_(manager), limits_(limits), log_(log),
      peer_(endpoint_text(stream_.socket())), machine_(handler, limits), started_(Clock::now()),
      last_activity_(started_) {
  if (limits.rate_bytes_per_second > 0)
    bucket_.emplace(limits.rate_bytes_per_second, rate_bucket_bytes(limits.rate_bytes_per_second), started_);
}

void Connection::start() {
  asio::dispatch(stream_.socket().get_executor(), [self = shared_from_this()] {
    std::error_code ignored;
    self->stream_.socket().set_option(asio::ip::tcp::no_delay(true), ignored);
    self->arm_timer(self->last_activity_ + self->limits_.idle_timeout);
    if (self->stream_.tls()) return self->peek_first_byte();
    self->session_started_ = true;
    self->read();
  });
}

// A TLS client opens with a handshake record (content type 22); a dpstream
// client with the frame magic. Peeking tells them apart without taking the
// byte from the handshake.
void Connection::peek_first_byte() {
  stream_.socket().async_receive(asio::buffer(scratch_.data(), 1), asio::socket_base::message_peek,
                                 [self = shared_from_this()](std::error_code ec, std::size_t) {
                                   if (self->closed_) return;
                                   if (ec) return self->close("closed before the TLS handshake: " + ec.message());
                                   if (self->scratch_[0] != 22) return self->refuse_in_clear();
                                   self->handshake();
                                 });
}

void Connection::handshake() {
  stream_.async_handshake([self = shared_from_this()](std::error_code ec) {
    if (self->closed_) return;
    if (ec) return self->close("TLS handshake failed: " + ec.message());
    self->session_started_ = true;
    self->last_activity_ = Clock::now();
    self->read();
  });
}

// The Error goes out in the clear, then what the client sent is read and
// dropped until it closes (closing with its bytes unread would reset the
// connection and could lose the Error on the way).
void Connection::refuse_in_clear() {
  clear_refusal_ = encode(ErrorMessage{Refusal::tls_required, "this port takes TLS: connect with --tls"});
  begin_closing("tls_required: a client without TLS on a TLS port");
  asio::async_write(stream_.socket(), asio::buffer(clear_refusal_),
                    [self = shared_from_this()](std::error_code ec, std::size_t) {
                      if (self->closed_) return;
                      if (ec) return self->close(*self->closing_);
                      std::error_code ignored;
                      self->stream_.socket().shutdown(asio::ip::tcp::socket::shutdown_send, ignored);
                      self->drain();
                    });
}

void Connection::drain() {
  stream_.socket().async_read_some(asio::buffer(scratch_), [self = shared_from_this()](std::error_code ec, std::size_t) {
    if (self->closed_) return;
    if (ec) return self->close(*self->closing_);
    self->drain();
  });
}

void Connection::stop(Refusal code, std::string why) {
  asio::post(stream_.socket().get_executor(), [self = shared_from_this(), code, why = std::move(why)] {
    if (self->closed_ || self->closing_) return;
    // Nothing can be said on a TLS stream before its handshake.
    if (!self->session_started_) return self->close(std::string(refusal_name(code)) + ": " + why);
    Reply reply;
    reply.frames.push_back(make_frame(ErrorMessage{code, why}));
    self->apply(reply);
    self->begin_closing(std::string(refusal_name(code)) + ": " + why);
    self->write();
  });
}

void Connection::read() {
  const std::span<std::uint8_t> space = machine_.writable();
  stream_.async_read_some(asio::buffer(space.data(), space.size()),
                          [self = shared_from_this()](std::error_code ec, std::size_t n) { self->on_read(ec, n); });
}

void Connection::on_read(std::error_code ec, std::size_t bytes) {
  if (closed_) return;
  if (ec) {
    if (closing_) return close(*closing_);
    return close(ec == asio::error::eof ? "client closed the connection" : "read error: " + ec.message());
  }
  last_activity_ = Clock::now();
  if (!closing_) {
    Reply reply;
    machine_.received(bytes, reply);
    apply(reply);
  }
  write();
  if (closing_ || closed_) return;
  if (pending_bytes_ > limits_.max_in_flight_bytes) read_paused_ = true;
  else read();
}

void Connection::apply(Reply& reply) {
  for (SharedFrame& f : reply.frames) {
    pending_bytes_ += f->size();
    pending_.push_back(std::move(f));
  }
  if (reply.end) begin_closing(*reply.end);
}

std::size_t Connection::batch_limit() const {
  if (!bucket_) return limits_.max_in_flight_bytes;
  return std::min(limits_.max_in_flight_bytes, std::size_t(rate_bucket_bytes(limits_.rate_bytes_per_second)));
}

bool Connection::rate_allows_write() {
  if (!bucket_) return true;
  const Clock::duration wait = bucket_->wait(Clock::now());
  if (wait == Clock::duration::zero()) return true;
  rate_waiting_ = true;
  rate_timer_.expires_after(wait);
  rate_timer_.async_wait([self = shared_from_this()](std::error_code ec) {
    self->rate_waiting_ = false;
    if (!ec) self->write();
  });
  return false;
}

void Connection::write() {
  if (writing_ || rate_waiting_ || closed_) return;
  if (!rate_allows_write()) return;
  batch_.clear();
  const std::size_t limit = batch_limit();
  while (!pending_.empty() && (batch_.buffers.empty() || batch_.bytes < limit)) {
    pending_bytes_ -= pending_.front()->size();
    batch_.bytes += pending_.front()->size();
    batch_.buffers.push_back(asio::buffer(*pending_.front()));
    batch_.frames.push_back(std::move(pending_.front()));
    pending_.pop_front();
  }
  if (!closing_ && pending_.empty()) add_chunk_pieces();
  if (batch_.buffers.empty()) {
    if (closing_) close(*closing_);
    return;
  }
  if (bucket_) bucket_->take(batch_.bytes, Clock::now());
  writing_ = true;
  stream_.async_write(batch_.buffers,
                      [self = shared_from_this()](std::error_code ec, std::size_t n) { self->on_write(ec, n); });
}

void Connection::add_chunk_pieces() {
  const std::size_t limit = batch_limit();
  while (batch_.bytes < limit) {
    Output out = machine_.next_output();
    if (std::holds_alternative<std::monostate>(out)) return;
    if (const DamagedChunk* damaged = std::get_if<DamagedChunk>(&out)) {
      log_("session " + std::to_string(id_) + " model " + machine_.session().model->summary.name + ": " +
           damaged->error.describe() + ", not sent");
      continue;
    }
    if (SharedFrame* frame = std::get_if<SharedFrame>(&out)) {
      batch_.bytes += (*frame)->size();
      batch_.buffers.push_back(asio::buffer(**frame));
      batch_.frames.push_back(std::move(*frame));
      continue;
    }
    const ChunkPiece& c = std::get<ChunkPiece>(out);
    PieceFrame& p = batch_.pieces.emplace_back();
    p.piece = c.bytes;
    p.last = c.last;
    p.fields = encode_chunk_fields(Chunk{c.chunk, 0, c.total_bytes, c.offset, c.bytes});
    const std::span<const std::uint8_t> parts[] = {p.fields, p.piece};
    p.envelope = make_envelope(MessageType::chunk, parts);
    batch_.buffers.push_back(asio::buffer(p.envelope.header));
    batch_.buffers.push_back(asio::buffer(p.fields));
    batch_.buffers.push_back(asio::buffer(p.piece.data(), p.piece.size()));
    batch_.buffers.push_back(asio::buffer(p.envelope.trailer));
    batch_.bytes += k_frame_overhead_bytes + p.fields.size() + p.piece.size();
  }
}

void Connection::on_write(std::error_code ec, std::size_t bytes) {
  writing_ = false;
  if (closed_) return;
  if (ec) return close("write error: " + ec.message());
  last_activity_ = Clock::now();
  Session& session = machine_.session();
  session.bytes_sent += bytes;
  for (const PieceFrame& p : batch_.pieces) {
    if (limits_.release_sent_pages) session.model->release_pages(p.piece);
    session.chunks_sent += p.last;
  }
  batch_.clear();
  write();
  if (read_paused_ && !closing_ && pending_bytes_ <= limits_.max_in_flight_bytes) {
    read_paused_ = false;
    read();
  }
}

void Connection::begin_closing(std::string why) {
  if (closing_) return;
  closing_ = std::move(why);
  close_deadline_ = Clock::now() + limits_.close_grace;
  arm_timer(close_deadline_);
}

void Connection::close(const std::string& why) {
  if (closed_) return;
  closed_ = true;
  stream_.close();
  timer_.cancel();
  rate_timer_.cancel();
  const double seconds = std::chrono::duration<double>(Clock::now() - started_).count();
  char duration[32];
  std::snprintf(duration, sizeof duration, "%.3f", seconds);
  const Session& session = machine_.session();
  log_("session " + std::to_string(id_) + " peer " + peer_ + " model " +
       (session.model ? session.model->summary.name : std::string("-")) + " chunks " +
       std::to_string(session.chunks_sent) + " bytes " + std::to_string(session.bytes_sent) + " duration " +
       duration + " s ended: " + why);
  manager_.remove(shared_from_this());
}

void Connection::arm_timer(Clock::time_point deadline) {
  timer_.expires_at(deadline);
  timer_.async_wait([self = shared_from_this()](std::error_code ec) { self->on_timer(ec); });
}

void Connection::on_timer(std::error_code ec) {
  if (closed_ || ec == asio::error::operation_aborted) return;
  const Clock::time_point now = Clock::now();
  if (!session_started_ && !closing_ && now - last_activity_ >= limits_.idle_timeout)
    return close("no TLS handshake within " + std::to_string(limits_.idle_timeout.count()) + " ms");
  if (closing_) {
    if (now >= close_deadline_) return close(*closing_ + " (did not drain in time)");
    return arm_timer(close_deadline_);
  }
  if (now - last_activity_ >= limits_.idle_timeout) {
    const std::string why = "no byte read or written for " + std::to_string(limits_.idle_timeout.count()) + " ms";
    Reply reply;
    reply.frames.push_back(make_frame(ErrorMessage{Refusal::idle_timeout, why}));
    apply(reply);
    begin_closing("idle timeout: " + why);
    return write();
  }
  arm_timer(last_activity_ + limits_.idle_timeout);
}

} // namespace dp::server
