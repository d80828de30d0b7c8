#include "server.hpp"

#include "connection.hpp"
#include "connection_manager.hpp"
#include "request_handler.hpp"
#include "stream.hpp"
#include "tls_context.hpp"

#include <asio.hpp>

#include <atomic>
#include <csignal>
#include <signal.h> // pthread_sigmask
#include <cstdio>
#include <thread>
#include <vector>

namespace dp::server {

struct Server::Impl {
  Impl(const Catalog& catalog, ServerOptions opts)
      : options(std::move(opts)), handler(catalog, options.limits, options.token), strand(asio::make_strand(io)),
        acceptor(strand), signals(strand), manager(strand, options.limits.max_sessions) {
    if (!options.log) options.log = [](const std::string& line) { std::fprintf(stderr, "dpserve: %s\n", line.c_str()); };
  }

  void accept() {
    acceptor.async_accept(asio::make_strand(io), [this](std::error_code ec, asio::ip::tcp::socket socket) {
      if (!acceptor.is_open()) return;
      if (!ec)
        manager.start(std::make_shared<Connection>(tls ? Stream(std::move(socket), *tls) : Stream(std::move(socket)),
                                                   ++sessions, manager, handler, options.limits, options.log));
      else
        options.log("accept failed: " + ec.message());
      accept();
    });
  }

  void shut_down() {
    std::error_code ignored;
    acceptor.close(ignored);
    signals.cancel(ignored);
    manager.stop_all();
  }

  ServerOptions options;
  std::shared_ptr<asio::ssl::context> tls; // set by listen() when the port takes TLS
  RequestHandler handler;
  asio::io_context io;
  asio::strand<asio::io_context::executor_type> strand; // acceptor, signals and manager
  asio::ip::tcp::acceptor acceptor;
  asio::signal_set signals;
  ConnectionManager manager;
  std::uint64_t sessions = 0;
  std::atomic<bool> stop_requested{false};
};

Server::Server(const Catalog& catalog, ServerOptions options)
    : impl_(std::make_unique<Impl>(catalog, std::move(options))) {}

Server::~Server() = default;

Status Server::listen() {
  Impl& s = *impl_;
  if (s.options.tls_cert.empty() != s.options.tls_key.empty())
    return make_error(ErrorCode::invalid_argument, "TLS needs both a certificate and a key");
  if (!s.options.tls_cert.empty()) {
    Result<std::shared_ptr<asio::ssl::context>> tls = make_tls_context(s.options.tls_cert, s.options.tls_key);
    if (!tls) return tls.error();
    s.tls = std::move(tls.value());
  }
  std::error_code ec;
  const asio::ip::address address = asio::ip::make_address(s.options.bind, ec);
  if (ec) return make_error(ErrorCode::invalid_argument, "bind address '" + s.options.bind + "': " + ec.message());
  const asio::ip::tcp::endpoint endpoint(address, s.options.port);
  s.acceptor.open(endpoint.protocol(), ec);
  if (!ec) s.acceptor.set_option(asio::ip::tcp::acceptor::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(endpoint, ec);
  if (!ec) s.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) return make_error(ErrorCode::io, "cannot listen on " + s.options.bind + ":" +
                                               std::to_string(s.options.port) + ": " + ec.message());
  return {};
}

std::string Server::address() const {
  std::error_code ec;
  const asio::ip::tcp::endpoint e = impl_->acceptor.local_endpoint(ec);
  if (ec) return "";
  const std::string host = e.address().to_string();
  return (e.address().is_v6() ? "[" + host + "]" : host) + ":" + std::to_string(e.port());
}

std::uint16_t Server::port() const {
  std::error_code ec;
  const asio::ip::tcp::endpoint e = impl_->acceptor.local_endpoint(ec);
  return ec ? 0 : e.port();
}

void Server::run() {
  Impl& s = *impl_;
  asio::dispatch(s.strand, [&s] {
    if (s.stop_requested) return s.shut_down();
    if (s.options.handle_signals) {
      s.signals.add(SIGINT);
      s.signals.add(SIGTERM);
      s.signals.async_wait([&s](std::error_code ec, int signal) {
        if (ec) return;
        s.options.log(std::string("received ") + (signal == SIGINT ? "SIGINT" : "SIGTERM") + ", shutting down");
        s.shut_down();
      });
    }
    s.accept();
  });
  std::vector<std::thread> pool;
  for (int i = 1; i < s.options.threads; ++i) pool.emplace_back([&s] { s.io.run(); });
  s.io.run();
  for (std::thread& t : pool) t.join();
  if (s.options.handle_signals) {
    // A second SIGINT or SIGTERM may follow the first (`timeout` sends it to the child and to its
    // process group): once the signal set is gone (~Server) it would kill the process with the
    // default action, so a clean stop would exit 143. Blocked now, it stays pending until the exit.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  }
}

void Server::stop() {
  impl_->stop_requested = true;
  asio::post(impl_->strand, [s = impl_.get()] { s->shut_down(); });
}

} // namespace dp::server
