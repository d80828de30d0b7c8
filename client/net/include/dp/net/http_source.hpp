// A store on any web server, object store or CDN, read with HTTP range
// requests (libcurl): the client chooses what to fetch, with the selection
// the server runs (select_nodes in lod_select.hpp).
//
// It reads the header and the node table (one range of
// first_request_bytes, a second when the table is longer), then, for the
// latest View, the nodes select_nodes picks in its fetch order (and, with
// k_view_prefetch, the rest of the model after them), each request carrying
// a node and its wanted neighbours in the file (next_range, up to
// max_range_bytes). Up to max_in_flight requests run at once over as many
// keep-alive connections.
//
// Every payload is checked against the table's checksum as it arrives: a
// damaged node is reported (ReceiverStats::damaged) and skipped, the rest
// still arrives. Refused, with a named error: a server that ignores Range
// (200 instead of 206; the transfer is aborted, the file is not downloaded),
// 401/403/404/416 and other 4xx, a response for other bytes than asked, and
// a file that changed between requests (ETag, Last-Modified, size, or, after
// a reconnect, the header's bytes). With reconnect on, a lost connection, a
// stall or a 5xx is retried with exponential backoff, asking only for the
// nodes still missing.
#pragma once

#include <dp/net/source.hpp>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace dp::net {

struct HttpSourceOptions {
  std::string url;                  // http:// or https:// to the .dps file
  std::vector<std::string> headers; // "Name: value", sent with every request (Authorization, say)
  std::string agent = "dpstream-http";
  bool keep_payloads = false; // keep each node's encoded payload (to write a copy of the store)
  bool reconnect = false;
  int max_reconnects = 8; // consecutive failed attempts before giving up
  std::chrono::milliseconds backoff_initial{100}, backoff_max{3000};
  std::chrono::milliseconds connect_timeout{5000};
  // A transfer slower than 1 byte/s for this long counts as a lost connection.
  std::chrono::seconds stall_timeout{10};
  // Requests in flight at once (and keep-alive connections to the host), 1..64.
  int max_in_flight = 4;
  // Bytes of one request for nodes (a node larger is fetched whole): what is
  // still wanted divided by max_in_flight, within [min_range_bytes, max_range_bytes].
  std::uint64_t min_range_bytes = 16 * 1024, max_range_bytes = 256 * 1024;
  // The first range: the header and the table of up to 143 nodes (a longer table takes a second request).
  std::uint64_t first_request_bytes = 16 * 1024;
};

class HttpSource final : public Source {
public:
  explicit HttpSource(HttpSourceOptions options);
  ~HttpSource() override; // stop()
  HttpSource(const HttpSource&) = delete;
  HttpSource& operator=(const HttpSource&) = delete;

  void start() override;
  void send_view(const protocol::View& view) override;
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
  std::unique_ptr<Impl> impl_;
};

} // namespace dp::net
