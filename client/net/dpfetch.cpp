// dpfetch: streams a model from a dpserve (or, with --url, reads a store on
// a web server by HTTP range requests) without any GL, view after view, and
// can write what it received as a local store (the same bytes as the
// server's, when complete). With --clients N it runs N sessions at once and
// reports the aggregate throughput.
#include <dp/net/access.hpp>
#include <dp/net/endpoint.hpp>
#include <dp/net/http_source.hpp>
#include <dp/net/receiver.hpp>
#include <dp/net/view_spec.hpp>
#include <dp/store.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct Fetch {
  std::unique_ptr<dp::net::Source> receiver;
  std::vector<dp::protocol::View> views; // built once the model's bounds are known
  std::size_t views_sent = 0;
  std::vector<std::vector<std::uint8_t>> payloads; // by chunk, when writing a copy
  bool done = false;
};

bool view_done_seen(const dp::net::ReceiverStats& stats, std::uint32_t sequence) {
  return std::any_of(stats.views_done.begin(), stats.views_done.end(),
                     [&](const dp::net::ViewDoneRecord& r) { return r.sequence == sequence; });
}

nlohmann::json optional_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

// Nearest-rank percentile of sorted values; 0 when there are none.
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const std::size_t rank = std::size_t(std::ceil(p / 100.0 * double(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"Stream a model from a dpserve (no GL). Views are sent in order, each once the server has sent\n"
               "everything the previous one needs; the last one also asks for the rest of the model, unless\n"
               "--visible-only. Exit status: 0 done, 1 error, 2 timeout, 3 done but damaged nodes were skipped (--url)."};
  std::string endpoint, model, url, out_path, stats_path, viewport = "800x600", up = "z", ca_file, token_file;
  std::vector<std::string> view_specs, headers;
  int requests = 4;
  bool visible_only = false, reconnect = false, quiet = false, tls = false;
  double timeout_seconds = 60.0;
  float sse = 1.0f;
  int clients = 1;
  app.add_option("HOST:PORT", endpoint, "the server (not with --url)");
  app.add_option("MODEL", model, "model name, as dpserve lists it");
  app.add_option("--url", url, "read the store at this http:// or https:// URL with range requests instead of a dpserve");
  app.add_option("--header", headers, "with --url: 'Name: value' sent with every request (Authorization), repeatable");
  app.add_option("--requests", requests, "with --url: HTTP requests in flight at once")
      ->capture_default_str()->check(CLI::Range(1, 64));
  app.add_option("-o,--output", out_path, "write the streamed model as a store (needs the whole model)");
  app.add_option("--view", view_specs, "NAME[@DISTANCE_FACTOR], repeatable (default three-quarter)");
  app.add_option("--viewport", viewport, "WIDTHxHEIGHT the views are for")->capture_default_str();
  app.add_option("--up", up, "the model's up axis for the named views: x, y or z")->capture_default_str()
      ->check(CLI::IsMember({"x", "y", "z"}));
  app.add_flag("--visible-only", visible_only, "stop once the last view's chunks have arrived");
  app.add_option("--sse", sse, "pixels of projected error the views accept: the server selects a hierarchy's "
                               "nodes for it (dp::select_nodes)")
      ->capture_default_str()->check(CLI::Range(1e-3, 1e6));
  app.add_flag("--reconnect", reconnect, "retry a lost connection with backoff, asking only for missing chunks");
  app.add_option("--timeout", timeout_seconds, "give up after this many seconds")->capture_default_str();
  app.add_option("--clients", clients, "concurrent sessions (throughput measurement)")
      ->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--stats", stats_path, "write timings and byte counts as JSON");
  app.add_flag("--tls", tls, "connect with TLS, verifying the server's certificate and host name");
  app.add_option("--ca", ca_file, "with --tls: trust the certificates in this PEM file (default: the system's)")
      ->check(CLI::ExistingFile);
  app.add_option("--token-file", token_file, "send the access token in this file");
  app.add_flag("-q,--quiet", quiet, "no summary on stderr");
  CLI11_PARSE(app, argc, argv);

  dp::net::ReceiverOptions options;
  if (!url.empty() && (!endpoint.empty() || !model.empty())) {
    std::fprintf(stderr, "dpfetch: error: give HOST:PORT MODEL or --url, not both\n");
    return 1;
  }
  if (url.empty() && model.empty()) {
    std::fprintf(stderr, "dpfetch: error: give HOST:PORT MODEL (a dpserve) or --url URL (a store on a web server)\n");
    return 1;
  }
  if (url.empty() && !headers.empty()) {
    std::fprintf(stderr, "dpfetch: error: --header needs --url\n");
    return 1;
  }
  if (!url.empty() && (tls || !token_file.empty())) {
    std::fprintf(stderr, "dpfetch: error: --tls and --token-file are for a dpserve; with --url use https:// and --header\n");
    return 1;
  }
  if (url.empty() && !dp::net::parse_endpoint(endpoint, options.host, options.port)) {
    std::fprintf(stderr, "dpfetch: error: '%s' is not HOST:PORT\n", endpoint.c_str());
    return 1;
  }
  if (dp::Status s = dp::net::set_access(options, tls, ca_file, token_file); !s) {
    std::fprintf(stderr, "dpfetch: error: %s\n", s.error().describe().c_str());
    return 1;
  }
  unsigned width = 0, height = 0;
  if (std::sscanf(viewport.c_str(), "%ux%u", &width, &height) != 2 || width == 0 || height == 0) {
    std::fprintf(stderr, "dpfetch: error: viewport '%s' is not WIDTHxHEIGHT\n", viewport.c_str());
    return 1;
  }
  if (view_specs.empty()) view_specs.push_back("three-quarter");
  if (!out_path.empty() && (clients != 1 || visible_only)) {
    std::fprintf(stderr, "dpfetch: error: -o needs one client and the whole model\n");
    return 1;
  }
  options.model = model;
  options.agent = "dpfetch";
  options.reconnect = reconnect;
  options.keep_payloads = !out_path.empty();

  const Clock::time_point t0 = Clock::now();
  const Clock::time_point deadline = t0 + std::chrono::milliseconds(std::int64_t(timeout_seconds * 1000.0));
  std::vector<Fetch> fetches(clients);
  dp::net::HttpSourceOptions http;
  http.url = url;
  http.headers = headers;
  http.agent = "dpfetch";
  http.reconnect = reconnect;
  http.keep_payloads = options.keep_payloads;
  http.max_in_flight = requests;
  for (Fetch& f : fetches) {
    if (url.empty()) f.receiver = std::make_unique<dp::net::Receiver>(options);
    else f.receiver = std::make_unique<dp::net::HttpSource>(http);
    f.receiver->start();
  }

  int status = 0;
  std::string failure;
  for (;;) {
    bool all_done = true;
    for (Fetch& f : fetches) {
      if (f.done) continue;
      dp::net::Source& r = *f.receiver;
      for (dp::net::ReceivedChunk& c : r.chunks().take())
        if (options.keep_payloads) {
          if (f.payloads.size() <= c.chunk) f.payloads.resize(c.chunk + 1);
          f.payloads[c.chunk] = std::move(c.payload);
        }
      const dp::net::ReceiverState state = r.state();
      if (state == dp::net::ReceiverState::failed) {
        failure = r.error();
        status = 1;
        f.done = true;
        continue;
      }
      const dp::net::ReceiverStats stats = r.stats();
      if (f.views.empty()) {
        if (const std::optional<dp::protocol::ModelInfo> info = r.model_info()) {
          for (std::size_t i = 0; i < view_specs.size(); ++i) {
            dp::Result<dp::protocol::View> v = dp::net::view_for_spec(view_specs[i], info->header, width, height,
                                                                          *dp::parse_up_axis(up));
            if (!v) {
              std::fprintf(stderr, "dpfetch: error: %s\n", v.error().message.c_str());
              return 1;
            }
            v.value().sequence = std::uint32_t(i + 1);
            v.value().error_budget_pixels = sse;
            if (i + 1 == view_specs.size() && !visible_only) v.value().flags |= dp::protocol::k_view_prefetch;
            f.views.push_back(v.value());
          }
        }
      }
      if (!f.views.empty() && f.views_sent < f.views.size() &&
          (f.views_sent == 0 || view_done_seen(stats, std::uint32_t(f.views_sent))))
        r.send_view(f.views[f.views_sent++]);
      f.done = state == dp::net::ReceiverState::complete ||
               (visible_only && f.views_sent == f.views.size() && !f.views.empty() &&
                view_done_seen(stats, std::uint32_t(f.views.size())));
      all_done = all_done && f.done;
    }
    if (all_done) break;
    if (Clock::now() > deadline) {
      failure = "timed out after " + std::to_string(timeout_seconds) + " s";
      status = 2;
      break;
    }
    fetches.front().receiver->chunks().wait(std::chrono::milliseconds(clients == 1 ? 50 : 5));
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  for (Fetch& f : fetches) {
    for (dp::net::ReceivedChunk& c : f.receiver->chunks().take())
      if (options.keep_payloads) {
        if (f.payloads.size() <= c.chunk) f.payloads.resize(c.chunk + 1);
        f.payloads[c.chunk] = std::move(c.payload);
      }
    f.receiver->stop();
  }

  const dp::net::Source& first = *fetches.front().receiver;
  const std::optional<dp::protocol::ModelInfo> info = first.model_info();
  const dp::net::ReceiverStats stats = first.stats();
  if (!url.empty() && model.empty()) model = info ? info->header.model_name : url;
  for (const std::string& d : stats.damaged) std::fprintf(stderr, "dpfetch: damaged: %s\n", d.c_str());
  if (status == 0 && !stats.damaged.empty()) {
    failure = std::to_string(stats.damaged.size()) + " damaged node(s) refused and skipped" +
              (out_path.empty() ? "" : ", no copy written");
    status = 3;
  }
  if (!out_path.empty() && status == 0) {
    if (!info || first.state() != dp::net::ReceiverState::complete) {
      failure = "the model did not arrive whole, no copy written";
      status = 1;
    } else {
      dp::StoreContents contents;
      contents.header = info->header;
      contents.chunks = info->chunks;
      contents.payloads = std::move(fetches.front().payloads);
      contents.payloads.resize(contents.chunks.size());
      dp::Result<std::vector<std::uint8_t>> bytes = dp::serialize_store(contents);
      dp::Status written = bytes ? dp::write_file_atomic(out_path, bytes.value()) : dp::Status(bytes.error());
      if (!written) {
        failure = written.error().describe();
        status = 1;
      }
    }
  }

  std::uint64_t total_bytes = 0, total_chunks = 0, total_requests = 0;
  int complete = 0;
  std::vector<double> completes;
  for (const Fetch& f : fetches) {
    const dp::net::ReceiverStats s = f.receiver->stats();
    total_bytes += s.bytes_received;
    total_chunks += s.chunks_held;
    total_requests += s.requests;
    if (f.receiver->state() == dp::net::ReceiverState::complete) ++complete;
    if (s.seconds_to_complete) completes.push_back(*s.seconds_to_complete);
  }
  std::sort(completes.begin(), completes.end());

  nlohmann::json j = {
      {"model", model},
      {"server", url.empty() ? endpoint : url},
      {"state", dp::net::receiver_state_name(first.state())},
      {"chunk_count", info ? info->chunks.size() : 0},
      {"chunks_held", stats.chunks_held},
      {"dps_held", stats.dps_held},
      {"model_dps", info ? info->header.dp_count : 0},
      {"bytes_received", stats.bytes_received},
      {"payload_bytes", stats.payload_bytes},
      {"raw_bytes", stats.dps_held * dp::k_raw_dp_bytes},
      {"wire_over_raw", stats.dps_held ? double(stats.bytes_received) / double(stats.dps_held * dp::k_raw_dp_bytes) : 0.0},
      {"connections", stats.connections},
      {"requests", stats.requests},
      {"damaged", stats.damaged},
      {"losses", stats.losses},
      {"seconds_to_model_info", optional_json(stats.seconds_to_model_info)},
      {"seconds_to_first_chunk", optional_json(stats.seconds_to_first_chunk)},
      {"seconds_to_complete", optional_json(stats.seconds_to_complete)},
      {"seconds", seconds},
  };
  nlohmann::json views = nlohmann::json::array();
  for (const dp::net::ViewDoneRecord& r : stats.views_done)
    views.push_back({{"view", r.sequence <= view_specs.size() ? view_specs[r.sequence - 1] : std::string("?")},
                     {"sequence", r.sequence},
                     {"chunks_held", r.chunks_held},
                     {"bytes_received", r.bytes_received},
                     {"seconds", r.seconds}});
  j["views"] = views;
  if (clients > 1) {
    j["clients"] = clients;
    j["clients_complete"] = complete;
    j["total_bytes_received"] = total_bytes;
    j["total_chunks"] = total_chunks;
    j["total_requests"] = total_requests;
    j["bytes_per_client"] = double(total_bytes) / clients;
    j["requests_per_client"] = double(total_requests) / clients;
    j["aggregate_mb_per_s"] = double(total_bytes) / seconds / 1e6;
    j["chunks_per_s"] = double(total_chunks) / seconds;
    j["seconds_to_complete_median"] = percentile(completes, 50);
    j["seconds_to_complete_p90"] = percentile(completes, 90);
    j["seconds_to_complete_p99"] = percentile(completes, 99);
    j["seconds_to_complete_max"] = percentile(completes, 100);
  }
  if (!stats_path.empty()) {
    std::ofstream out(stats_path);
    out << j.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "dpfetch: error: cannot write %s\n", stats_path.c_str());
      return 1;
    }
  }
  if (!quiet) {
    std::fprintf(stderr, "dpfetch: %s: %s, %u/%zu chunks, %llu DPs, %llu bytes on the wire in %.3f s\n", model.c_str(),
                 dp::net::receiver_state_name(first.state()), stats.chunks_held, info ? info->chunks.size() : 0,
                 (unsigned long long)stats.dps_held, (unsigned long long)stats.bytes_received, seconds);
    if (clients > 1)
      std::fprintf(stderr, "dpfetch: %d clients, %d complete: %.1f MB/s, %.0f chunks/s aggregate\n", clients, complete,
                   double(total_bytes) / seconds / 1e6, double(total_chunks) / seconds);
  }
  if (status != 0) std::fprintf(stderr, "dpfetch: error: %s\n", failure.c_str());
  return status;
}
