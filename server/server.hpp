// The dpstream server: accepts TCP connections (plain, or TLS on the whole port) and serves the catalog's
// models to each on a pool of threads. Stops on stop() or, when asked to
// handle them, on SIGINT / SIGTERM: no new connections, every session told
// and closed, then run() returns.
#pragma once

#include "catalog.hpp"
#include "limits.hpp"

#include <dp/error.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace dp::server {

struct ServerOptions {
  std::string bind = "127.0.0.1";
  std::uint16_t port = 7117; // 0: any free port (see Server::port())
  int threads = 2;
  Limits limits;
  // run() stops on SIGINT or SIGTERM, and leaves both blocked in the calling thread when it
  // returns (a repeat must not kill a process that stopped cleanly).
  bool handle_signals = false;
  // TLS on the port when both are set (PEM files, see tls_context.hpp); listen() loads them.
  std::string tls_cert, tls_key;
  std::string token; // the access token every Hello must carry (empty: none); never logged
  std::function<void(const std::string&)> log; // one line per call, no newline; default: stderr
};

class Server {
public:
  Server(const Catalog& catalog, ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds and listens; after success address() and port() are the real ones.
  Status listen();
  std::string address() const; // "127.0.0.1:7117"
  std::uint16_t port() const;
  // Serves until stopped; the calling thread is one of the pool's.
  void run();
  // From any thread, also before run().
  void stop();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace dp::server
