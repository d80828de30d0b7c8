// A connection's byte stream: plain TCP, or TLS over TCP, chosen at accept
// (by the listener's settings). The connection owns it and calls it the same
// way whichever it is; only the start differs (a TLS stream handshakes first).
#pragma once

#include <asio.hpp>
#include <asio/ssl.hpp>

#include <cstdint>
#include <utility>
#include <variant>
#include <vector>

namespace dp::server {

class Stream {
public:
  using Socket = asio::ip::tcp::socket;
  using Tls = asio::ssl::stream<Socket>;

  explicit Stream(Socket socket) : stream_(std::in_place_type<Socket>, std::move(socket)) {}
  // TLS over the socket; async_handshake() before anything is read or written.
  Stream(Socket socket, asio::ssl::context& context) : stream_(std::in_place_type<Tls>, std::move(socket), context) {}

  bool tls() const { return std::holds_alternative<Tls>(stream_); }
  // The TCP socket underneath: options, endpoints, peeking, writing in the clear.
  Socket& socket() {
    if (Socket* s = std::get_if<Socket>(&stream_)) return *s;
    return std::get<Tls>(stream_).next_layer();
  }
  const Socket& socket() const { return const_cast<Stream*>(this)->socket(); }

  // TLS: the server side of the handshake. Plain: handler(no error), posted.
  template <class Handler>
  void async_handshake(Handler&& handler) {
    if (Tls* s = std::get_if<Tls>(&stream_)) return s->async_handshake(asio::ssl::stream_base::server, std::forward<Handler>(handler));
    asio::post(socket().get_executor(), [h = std::forward<Handler>(handler)]() mutable { h(std::error_code()); });
  }

  template <class Handler>
  void async_read_some(asio::mutable_buffer buffer, Handler&& handler) {
    std::visit([&](auto& s) { s.async_read_some(buffer, std::forward<Handler>(handler)); }, stream_);
  }

  // Writes all of `buffers`, which must stay valid until the handler runs.
  // TLS copies them into one buffer first: it encrypts a copy anyway, and so
  // sends full records rather than one per small header.
  template <class Handler>
  void async_write(const std::vector<asio::const_buffer>& buffers, Handler&& handler) {
    if (Socket* s = std::get_if<Socket>(&stream_)) return asio::async_write(*s, buffers, std::forward<Handler>(handler));
    tls_out_.resize(asio::buffer_size(buffers));
    asio::buffer_copy(asio::buffer(tls_out_), buffers);
    asio::async_write(std::get<Tls>(stream_), asio::buffer(tls_out_), std::forward<Handler>(handler));
  }

  // Both directions shut and the socket closed; pending operations complete
  // with operation_aborted. No TLS close_notify: the session has already said
  // Bye or Error in its own frames.
  void close() {
    std::error_code ignored;
    socket().shutdown(Socket::shutdown_both, ignored);
    socket().close(ignored);
  }

private:
  std::variant<Socket, Tls> stream_;
  std::vector<std::uint8_t> tls_out_;
};

} // namespace dp::server
