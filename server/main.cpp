// dpserve: serves the .dps stores of a folder (or the built-in teapot) to
// dpstream clients over TCP.
#include "catalog.hpp"
#include "server.hpp"
#include "token_bucket.hpp"

#include <dp/protocol/access_token.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <csignal>
#include <cstdio>

int main(int argc, char** argv) {
  CLI::App app{"Serve differential point stores to dpstream clients.\n"
               "With no --root, serves the built-in teapot, building its store into the cache folder once."};
  std::string root, cache = dp::server::default_cache_dir();
  dp::server::ServerOptions options;
  double idle_seconds = double(options.limits.idle_timeout.count()) / 1000.0;
  bool keep_pages = false;
  std::string token_file;
  app.add_option("--root", root, "folder of .dps stores, served by model name");
  app.add_option("--cache", cache, "where the built-in teapot's store is kept")->capture_default_str();
  app.add_option("--bind", options.bind, "address to listen on")->capture_default_str();
  app.add_option("--port", options.port, "TCP port (0: any free port)")->capture_default_str();
  app.add_option("--threads", options.threads, "worker threads")->capture_default_str()->check(CLI::Range(1, 64));
  app.add_option("--max-sessions", options.limits.max_sessions, "concurrent sessions")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--idle-timeout", idle_seconds, "seconds without a byte read or written before a session ends")
      ->capture_default_str()->check(CLI::Range(0.05, 86400.0));
  app.add_option("--max-in-flight", options.limits.max_in_flight_bytes, "bytes handed to a session's socket at once")
      ->capture_default_str()->check(CLI::Range(std::size_t(4096), std::size_t(1) << 30));
  app.add_option("--piece-bytes", options.limits.max_piece_bytes, "largest chunk piece in one frame")
      ->capture_default_str()->check(CLI::Range(1u, 64u << 20));
  app.add_option("--rate", options.limits.rate_bytes_per_second,
                 "bytes a second written to each session (a token bucket of 50 ms; 0: no limit)")
      ->capture_default_str()->check(CLI::Range(0.0, 1e12));
  app.add_flag("--keep-pages", keep_pages, "keep sent store pages resident (default: release them after sending)");
  app.add_option("--tls-cert", options.tls_cert, "TLS on the port: certificate chain (PEM)")->check(CLI::ExistingFile);
  app.add_option("--tls-key", options.tls_key, "TLS on the port: the certificate's private key (PEM)")
      ->check(CLI::ExistingFile);
  app.add_option("--token-file", token_file, "serve only clients whose Hello carries the token in this file");
  CLI11_PARSE(app, argc, argv);
  options.limits.idle_timeout = std::chrono::milliseconds(std::int64_t(idle_seconds * 1000.0));
  options.limits.release_sent_pages = !keep_pages;
  options.handle_signals = true;
  // Under a rate limit a piece fits the bucket, so a slow link's bursts stay short.
  if (options.limits.rate_bytes_per_second > 0)
    options.limits.max_piece_bytes = std::min<std::uint32_t>(
        options.limits.max_piece_bytes,
        std::uint32_t(dp::server::rate_bucket_bytes(options.limits.rate_bytes_per_second)));

  auto log = [](const std::string& line) { std::fprintf(stderr, "dpserve: %s\n", line.c_str()); };
  if (options.tls_cert.empty() != options.tls_key.empty()) {
    std::fprintf(stderr, "dpserve: error: --tls-cert and --tls-key go together\n");
    return 1;
  }
  if (!token_file.empty()) {
    dp::Result<std::string> token = dp::protocol::read_token_file(token_file);
    if (!token) {
      std::fprintf(stderr, "dpserve: error: %s\n", token.error().describe().c_str());
      return 1;
    }
    options.token = std::move(token.value());
    if (options.tls_cert.empty()) log("warning: an access token without TLS travels in the clear");
  }
  dp::Result<dp::server::Catalog> catalog =
      root.empty() ? dp::server::Catalog::builtin_teapot(cache, log) : dp::server::Catalog::open_root(root, log);
  if (!catalog) {
    std::fprintf(stderr, "dpserve: error: %s\n", catalog.error().describe().c_str());
    return 1;
  }
  // A peer closing mid-write must be an error code on that session, not a signal for the process.
  std::signal(SIGPIPE, SIG_IGN);
  dp::server::Server server(catalog.value(), options);
  if (dp::Status s = server.listen(); !s) {
    std::fprintf(stderr, "dpserve: error: %s\n", s.error().describe().c_str());
    return 1;
  }
  if (!options.tls_cert.empty()) log("TLS on " + server.address());
  if (!options.token.empty()) log("an access token is required");
  std::printf("listening on %s\n", server.address().c_str());
  std::fflush(stdout);
  server.run();
  log("stopped");
  return 0;
}
