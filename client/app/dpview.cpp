// dpview: draws a DP store (or a model's exact surface) with any render path,
// headless into PNG files or in a window with an orbit camera. With --connect
// it streams the model from a dpserve instead, with --url it reads a store on
// a web server by HTTP range requests: a network thread receives and decodes
// chunks, and every frame adds what arrived and draws what it holds.
// A window and a headless run draw the same frames from the same bytes: both
// render into the renderer's framebuffer, and the window only shows it.
//
// main() parses, loads the scene, creates the context and loops; the roles
// are: Options (the command line), Scene (what is drawn, its frame and
// camera), Stream (the --connect or --url session), Controls (window input), Outputs.
#include <dp/camera.hpp>
#include <dp/codec.hpp>
#include <dp/mesh_io.hpp>
#include <dp/model_io.hpp>
#include <dp/lod_select.hpp>
#include <dp/net/access.hpp>
#include <dp/net/cut_draw.hpp>
#include <dp/net/endpoint.hpp>
#include <dp/net/http_source.hpp>
#include <dp/net/node_cache.hpp>
#include <dp/net/receiver.hpp>
#include <dp/render/frame_timing.hpp>
#include <dp/render/gl_context.hpp>
#include <dp/render/image.hpp>
#include <dp/render/reference_mesh.hpp>
#include <dp/render/reference_point_set.hpp>
#include <dp/point_sampling.hpp>
#include <dp/render/renderer.hpp>
#include <dp/sampling.hpp>
#include <dp/store.hpp>

#include <CLI/CLI.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace {

using namespace dp;
using namespace dp::render;
using Clock = std::chrono::steady_clock;

// Thrown from the helpers below with the message main prints; exit status 1.
struct Failure {
  std::string message;
};

[[noreturn]] void fail(const std::string& message) { throw Failure{message}; }
[[noreturn]] void fail(const Error& e) { throw Failure{e.describe()}; }
void check(const Status& s) {
  if (!s) fail(s.error());
}

std::optional<glm::dvec3> parse_vec3(const std::string& text) {
  glm::dvec3 v;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v.x, &v.y, &v.z, &tail) != 3) return std::nullopt;
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return std::nullopt;
  return v;
}

// ---- Options: the command line ------------------------------------------

struct Options {
  std::string store, model, out, stats, normals_out, size = "800x600", shading = "dp", light = "both";
  std::string eye, target, up = "z", view = "three-quarter", light_position;
  std::string connect, url, progress_dir, ca, token_file;
  std::vector<std::string> headers;
  double fov = 40.0, timeout = 60.0, sse = 1.0, memory_mb = 0.0, orbit = 0.0;
  int frames = 1, maps = 256, map_size = 32, reference_grid = 96, chunks_per_frame = 0;
  float shininess = 32.0f;
  bool headless = false, moving_light = false, reconnect = false, until_complete = false, tls = false;
  bool frames_given = false;
  // Derived by validate().
  int width = 0, height = 0;
  Path path = Path::dp;
  LightMode light_mode = LightMode::both;
  bool streaming() const { return !connect.empty() || !url.empty(); }
  // The source named in messages: HOST:PORT or the URL.
  const std::string& source() const { return connect.empty() ? url : connect; }
};

void add_options(CLI::App& app, Options& o) {
  app.add_option("--store", o.store, "DP store (.dps) to draw");
  app.add_option("--connect", o.connect, "stream the model from a dpserve at HOST:PORT instead of a local store");
  app.add_option("--url", o.url,
                 "read the store at this http:// or https:// URL with range requests (any web server or CDN) "
                 "instead of a local store");
  app.add_option("--header", o.headers, "with --url: 'Name: value' sent with every request (Authorization), repeatable");
  app.add_option("--model", o.model,
                 "with --connect: the served model's name (it need not exist locally); otherwise the model for "
                 "the reference path (built-in name or .bpt/.obj; default: the store's model)");
  app.add_flag("--reconnect", o.reconnect, "with --connect: retry a lost connection with backoff");
  app.add_flag("--tls", o.tls, "with --connect: TLS, verifying the server's certificate and host name");
  app.add_option("--ca", o.ca, "with --tls: trust the certificates in this PEM file (default: the system's)")
      ->check(CLI::ExistingFile);
  app.add_option("--token-file", o.token_file, "with --connect: send the access token in this file");
  app.add_option("--timeout", o.timeout, "with --connect: give up after this many seconds (headless) or "
                                         "on connecting (window)")
      ->capture_default_str()->check(CLI::Range(0.1, 86400.0));
  app.add_option("--chunks-per-frame", o.chunks_per_frame,
                 "with --connect: add at most this many received chunks per frame (0: all; shows the "
                 "progression on a fast link)")
      ->capture_default_str()->check(CLI::Range(0, 1000000));
  app.add_option("--sse", o.sse,
                 "of a hierarchy: draw (and, with --connect, fetch) the cut whose nodes project at most this many "
                 "pixels of geometric error (dp::select_nodes)")
      ->capture_default_str()->check(CLI::Range(1e-3, 1e6));
  app.add_option("--memory-mb", o.memory_mb,
                 "with --connect: hold at most this many MiB of decoded DPs (72 bytes each); nodes outside the cut "
                 "are evicted, least recently drawn first, and fetched again when needed (0: no limit)")
      ->capture_default_str()->check(CLI::Range(0.0, 1e6));
  app.add_flag("--until-complete", o.until_complete,
               "with --connect: stop once the whole model is drawn (what a headless run does by default; "
               "closes a window)");
  app.add_option("--progress-dir", o.progress_dir,
                 "write every frame as DIR/frame_NNNN.png (and, headless, up to 16 frames side by side as DIR/strip.png)");
  app.add_flag("--headless", o.headless, "render without a window (EGL surfaceless)");
  app.add_option("--out", o.out, "PNG file for the last frame");
  app.add_option("--size", o.size, "frame size WxH")->capture_default_str();
  app.add_option("--shading", o.shading, "render path: dp, dp-analytic, square, rect, ellipse, reference")
      ->capture_default_str();
  app.add_option("--light", o.light, "light mode: diffuse, specular, both")->capture_default_str();
  app.add_option("--view", o.view, "canonical view: front, back, left, right, top, bottom, three-quarter")
      ->capture_default_str();
  app.add_option("--up", o.up, "the model's up axis for --view (x, y or z), or an up direction x,y,z")
      ->capture_default_str();
  app.add_option("--eye", o.eye, "camera position x,y,z, world coordinates (overrides the view's)");
  app.add_option("--target", o.target, "point looked at x,y,z, world coordinates");
  app.add_option("--fov", o.fov, "vertical field of view, degrees")->capture_default_str()->check(CLI::Range(1.0, 170.0));
  app.add_option("--light-position", o.light_position, "point light x,y,z, world coordinates (default: above right of the eye)");
  app.add_flag("--moving-light", o.moving_light, "turn the light 10 degrees about the view's up axis every frame");
  app.add_option("--orbit", o.orbit,
                 "turn the camera this many degrees about its up axis through the target every frame (a "
                 "headless stream then runs for --frames, not until its cut is complete)")
      ->capture_default_str()->check(CLI::Range(-180.0, 180.0));
  app.add_option("--shininess", o.shininess, "Blinn-Phong exponent")->capture_default_str()->check(CLI::Range(1.0, 10000.0));
  app.add_option("--frames", o.frames, "frames to draw (timings are their median); a window stays open until closed unless given")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--stats", o.stats, "write frame statistics as JSON to this file");
  app.add_option("--normals-out", o.normals_out, "write the last frame's world normals as a float PFM file");
  app.add_option("--maps", o.maps, "normal maps (rho values)")->capture_default_str()->check(CLI::Range(2, 2048));
  app.add_option("--map-size", o.map_size, "normal map texels per side")->capture_default_str()->check(CLI::Range(2, 1024));
  app.add_option("--reference-grid", o.reference_grid, "reference tessellation: quads per patch side")
      ->capture_default_str()->check(CLI::Range(1, 4096));
}

// Checks what CLI11 cannot and fills the derived fields; throws Failure.
void validate(Options& o) {
  char tail = 0;
  if (std::sscanf(o.size.c_str(), "%dx%d%c", &o.width, &o.height, &tail) != 2 || o.width < 1 || o.height < 1 ||
      o.width > k_max_image_side || o.height > k_max_image_side)
    fail("--size must be WxH with 1.." + std::to_string(k_max_image_side) + ", got '" + o.size + "'");
  const std::optional<Path> path = parse_path(o.shading);
  if (!path) fail("unknown --shading '" + o.shading + "' (dp, dp-analytic, square, rect, ellipse, reference)");
  o.path = *path;
  const std::optional<LightMode> light = parse_light_mode(o.light);
  if (!light) fail("unknown --light '" + o.light + "' (diffuse, specular, both)");
  o.light_mode = *light;
  if (o.streaming() && !o.store.empty()) fail("give --store, --connect or --url, not two");
  if (!o.connect.empty() && !o.url.empty()) fail("give --connect or --url, not both");
  if (!o.connect.empty() && o.model.empty()) fail("--connect needs --model NAME (the served model)");
  if (!o.headers.empty() && o.url.empty()) fail("--header needs --url");
  if (o.store.empty() && o.model.empty() && o.url.empty()) fail("give --store FILE.dps and/or --model MODEL");
  if (o.path != Path::reference && o.store.empty() && !o.streaming())
    fail("--shading " + o.shading + " needs --store, --connect or --url");
  if (o.headless && o.out.empty() && o.stats.empty() && o.normals_out.empty() && o.progress_dir.empty())
    fail("--headless needs --out, --stats, --normals-out or --progress-dir");
  if (o.until_complete && !o.streaming()) fail("--until-complete needs --connect or --url");
  if ((o.tls || !o.token_file.empty()) && o.connect.empty()) fail("--tls and --token-file need --connect");
  // Evicted nodes are asked for again with the protocol's Dropped: a dpserve session only.
  if (o.memory_mb > 0 && o.connect.empty()) fail("--memory-mb needs --connect");
  if (o.orbit != 0.0 && o.streaming() && o.headless && !o.frames_given)
    fail("--orbit with --connect or --url --headless needs --frames (the stream never settles)");
  if (o.memory_mb > 0 && o.chunks_per_frame > 0) fail("--memory-mb and --chunks-per-frame do not go together");
  if (!parse_up_axis(o.up) && !parse_vec3(o.up)) fail("--up must be x, y, z or three finite numbers x,y,z, got '" + o.up + "'");
  if (!o.progress_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.progress_dir, ec);
    if (ec) fail("--progress-dir " + o.progress_dir + ": " + ec.message());
  }
}

// ---- Stream: the --connect or --url session -----------------------------

// One frame of a streamed session, for --stats.
struct StreamFrame {
  double seconds = 0; // since the receiver started
  std::uint64_t bytes_received = 0;
  std::uint64_t bytes_held = 0; // payload bytes of the chunks drawn: what the picture is made of
  std::size_t chunks = 0;
  std::uint64_t dps = 0;
  double worst_error_pixels = 0; // of the nodes drawn (cut mode)
  std::uint64_t memory_held = 0; // bytes (cut mode, node_cache.hpp)
  bool whole = false;            // no hole in the cut (cut mode)
};

bool same_camera(const Camera& a, const Camera& b) {
  return a.eye == b.eye && a.target == b.target && a.up == b.up && a.fov_y_degrees == b.fov_y_degrees &&
         a.aspect == b.aspect;
}

// The largest projected error of the nodes drawn, in pixels.
double worst_error(std::span<const ChunkInfo> nodes, std::span<const std::uint32_t> drawn, const Camera& camera,
                   int height) {
  double worst = 0;
  for (std::uint32_t i : drawn) worst = std::max(worst, projected_error_pixels(nodes[i], camera, height));
  return worst;
}

// Chunk ids (the renderer's keys) of table indices.
std::vector<std::uint32_t> chunk_ids(std::span<const ChunkInfo> nodes, std::span<const std::uint32_t> indices) {
  std::vector<std::uint32_t> ids;
  ids.reserve(indices.size());
  for (std::uint32_t i : indices) ids.push_back(nodes[i].chunk_id);
  return ids;
}

// Whether a store's nodes are drawn as a cut (a hierarchy) or all of them (one level).
bool draws_cut(const StoreHeader& header) { return header.level_count > 1; }

class Stream {
public:
  // Connects and waits (bounded by --timeout) for the ModelInfo, which frames the camera.
  explicit Stream(const Options& o) : o_(o) {
    if (!o.url.empty()) {
      net::HttpSourceOptions ho;
      ho.url = o.url;
      ho.headers = o.headers;
      ho.agent = "dpview";
      ho.reconnect = o.reconnect;
      receiver_ = std::make_unique<net::HttpSource>(ho);
    } else {
      net::ReceiverOptions ro;
      if (!net::parse_endpoint(o.connect, ro.host, ro.port)) fail("--connect must be HOST:PORT, got '" + o.connect + "'");
      ro.model = o.model;
      ro.agent = "dpview";
      ro.reconnect = o.reconnect;
      ro.stay_open = o.memory_mb > 0; // evicted nodes may be needed again
      if (Status s = net::set_access(ro, o.tls, o.ca, o.token_file); !s) fail(s.error().describe());
      auto receiver = std::make_unique<net::Receiver>(ro);
      dpserve_ = receiver.get();
      receiver_ = std::move(receiver);
    }
    receiver_->start();
    const std::string what = o.model.empty() ? "the store" : "'" + o.model + "'";
    while (!(info_ = receiver_->model_info())) {
      if (receiver_->state() == net::ReceiverState::failed)
        fail("cannot stream " + what + " from " + o.source() + ": " + receiver_->error());
      if (Clock::now() > deadline_) {
        char seconds[32];
        std::snprintf(seconds, sizeof seconds, "%g", o.timeout);
        const std::vector<std::string> losses = receiver_->stats().losses;
        fail("no answer from " + o.source() + " for " + what + " within " + seconds + " s" +
             (losses.empty() ? "" : " (last: " + losses.back() + ")"));
      }
      receiver_->chunks().wait(std::chrono::milliseconds(50));
    }
    cut_mode_ = draws_cut(info_->header) || o.memory_mb > 0;
    cache_.emplace(info_->chunks, std::uint64_t(o.memory_mb * 1024.0 * 1024.0));
    in_renderer_.assign(info_->chunks.size(), false);
  }
  // Ends the session (a Bye), so --stats reports its final state.
  void stop() { receiver_->stop(); }

  const protocol::ModelInfo& info() const { return *info_; }

  // Adds what arrived (at most --chunks-per-frame), draws the cut's draw set
  // (cut mode) and sends a View when the camera or the threshold changed.
  void update(Renderer& renderer, const Camera& world, const glm::dvec3& origin, int width, int height) {
    // Read before draining: whatever the source queued before it was complete is taken below.
    source_complete_ = receiver_->state() == net::ReceiverState::complete;
    const Camera camera = relative_camera(world, origin);
    if (cut_mode_ && (!selected_for_ || !same_camera(*selected_for_, world) || selected_height_ != height))
      select(camera, height, world);
    // Draining never blocks: take() only swaps a vector under the queue's lock.
    for (net::ReceivedChunk& c : receiver_->chunks().take()) pending_.push_back(std::move(c));
    const std::size_t n = o_.chunks_per_frame > 0 ? std::min<std::size_t>(pending_.size(), o_.chunks_per_frame)
                                                  : pending_.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (cut_mode_) admit(renderer, pending_[i], camera);
      else check(renderer.add_chunk(pending_[i].info.chunk_id, pending_[i].info, pending_[i].dps));
      bytes_held_ += pending_[i].info.payload_bytes;
    }
    pending_.erase(pending_.begin(), pending_.begin() + std::ptrdiff_t(n));
    if (cut_mode_) {
      draw_ = net::draw_set(info_->chunks, selection_.selection, in_renderer_, camera);
      renderer.set_drawn(chunk_ids(info_->chunks, draw_.nodes));
      cache_->mark_drawn(draw_, ++frame_);
      worst_ = worst_error(info_->chunks, draw_.nodes, camera, height);
    }
    const bool resend = starved_ && Clock::now() - view_time_ > std::chrono::milliseconds(250);
    if (!view_sent_ || !same_camera(*view_sent_, world) || resend) send_view(camera, width, height, world);
    stats_ = receiver_->stats();
    for (; losses_reported_ < stats_.losses.size(); ++losses_reported_)
      std::fprintf(stderr, "dpview: connection to %s lost (%s); reconnecting\n", o_.source().c_str(),
                   stats_.losses[losses_reported_].c_str());
    for (; damaged_reported_ < stats_.damaged.size(); ++damaged_reported_)
      std::fprintf(stderr, "dpview: damaged: %s\n", stats_.damaged[damaged_reported_].c_str());
  }

  // After a frame is drawn: records it; true when the loop should stop
  // (exit_status says why: 0 complete, 1 connection lost, 2 timed out).
  bool after_frame(const Renderer& renderer, bool windowed, int& exit_status) {
    const double now = std::chrono::duration<double>(Clock::now() - t_connect_).count();
    const std::uint64_t dps = cut_mode_ ? drawn_dps() : renderer.dp_count();
    frames_.push_back({now, stats_.bytes_received, bytes_held_, cut_mode_ ? draw_.nodes.size() : renderer.chunk_count(),
                       dps, worst_, memory_held(), cut_mode_ && draw_.whole});
    if (!seconds_to_first_frame_ && dps > 0) seconds_to_first_frame_ = now;
    if (cut_mode_ && draw_.whole && !seconds_to_whole_) seconds_to_whole_ = now;
    // Complete: the cut drawn whole (cut mode) or every node held, or (HTTP) every node
    // received or refused as damaged, and nothing left to add.
    const bool complete = (cut_mode_ ? draw_.final && pending_.empty() : renderer.chunk_count() == info_->chunks.size()) ||
                          (source_complete_ && pending_.empty() && !stats_.damaged.empty());
    if (complete && !seconds_to_complete_) seconds_to_complete_ = now;
    if (!complete && pending_.empty() && receiver_->state() == net::ReceiverState::failed && !failure_reported_) {
      std::fprintf(stderr, "dpview: error: connection to %s lost: %s; holding %zu of %zu chunks%s\n",
                   o_.source().c_str(), receiver_->error().c_str(), renderer.chunk_count(), info_->chunks.size(),
                   o_.reconnect ? "" : " (--reconnect retries)");
      failure_reported_ = true;
      exit_status = 1;
      if (!windowed) return true;
    }
    if (complete && !stats_.damaged.empty() && !damage_reported_) {
      std::fprintf(stderr, "dpview: error: %zu damaged node(s) refused and skipped; drew the rest (%zu chunks)\n",
                   stats_.damaged.size(), renderer.chunk_count());
      damage_reported_ = true;
      exit_status = 3;
    }
    if (complete) return (!windowed && o_.orbit == 0.0) || o_.until_complete;
    if (!windowed && Clock::now() > deadline_) {
      std::fprintf(stderr, "dpview: error: timed out after %g s holding %zu of %zu chunks\n", o_.timeout,
                   renderer.chunk_count(), info_->chunks.size());
      exit_status = 2;
      return true;
    }
    // Headless, nothing new to draw yet: wait for the network (bounded) rather than redraw the same picture.
    if (!windowed && pending_.empty()) receiver_->chunks().wait(std::chrono::milliseconds(100));
    return false;
  }

  std::uint64_t bytes_received() const { return stats_.bytes_received; }
  bool connection_lost() const { return failure_reported_; }
  bool cut_mode() const { return cut_mode_; }
  double worst_error_pixels() const { return worst_; }
  std::uint64_t memory_held() const { return cache_->bytes_held(); }
  nlohmann::json json(const Renderer& renderer) const;

private:
  // The cut for the camera: at --sse, or coarser so that it fits half the
  // memory budget (the other half holds the nodes standing in while the
  // cut's nodes arrive), the threshold sent in the View.
  void select(const Camera& camera, int height, const Camera& world) {
    selection_ = net::select_within(info_->chunks, camera, height, float(o_.sse), cache_->budget() / 2);
    if (!selection_.fits && !warned_budget_) {
      std::fprintf(stderr, "dpview: warning: --memory-mb %g is below the coarsest cut's %.1f MB\n", o_.memory_mb,
                   double(selection_.selection.dps * sizeof(DifferentialPoint)) / (1024.0 * 1024.0) * 2.0);
      warned_budget_ = true;
    }
    selected_for_ = world;
    selected_height_ = height;
  }

  // A node arrived: room is made for it under the budget (evicting replaced
  // nodes, each forgotten by the receiver) or it is refused, to ask again.
  void admit(Renderer& renderer, const net::ReceivedChunk& c, const Camera& camera) {
    const std::vector<ChunkInfo>& nodes = info_->chunks;
    const net::DrawSet now = net::draw_set(nodes, selection_.selection, in_renderer_, camera);
    const std::optional<std::vector<std::uint32_t>> evicted = cache_->make_room(c.chunk, selection_.selection, now);
    if (!evicted) {
      forget({c.chunk}, false);
      untold_.push_back(c.chunk);
      starved_ = true;
      ++refused_;
      return;
    }
    for (std::uint32_t e : *evicted) {
      renderer.remove_chunk(nodes[e].chunk_id);
      in_renderer_[e] = false;
      untold_.push_back(e);
    }
    if (!evicted->empty()) forget(*evicted, false);
    check(renderer.add_chunk(c.info.chunk_id, c.info, c.dps));
    cache_->hold(c.chunk);
    in_renderer_[c.chunk] = true;
  }

  // Tells the server which evicted nodes the picture wants again (only
  // those: a replaced node sent again would only be evicted again), then the View.
  void send_view(const Camera& camera, int width, int height, const Camera& world) {
    if (cut_mode_ && !untold_.empty()) {
      const std::vector<std::uint32_t> wanted = net::nodes_wanted(info_->chunks, selection_.selection, in_renderer_);
      std::vector<std::uint32_t> tell, keep;
      for (std::uint32_t c : untold_)
        (std::find(wanted.begin(), wanted.end(), c) != wanted.end() ? tell : keep).push_back(c);
      if (!tell.empty()) forget(tell, true);
      if (!tell.empty() && !(dpserve_ && dpserve_->server_takes_dropped()) && !warned_dropped_) {
        std::fprintf(stderr, "dpview: warning: the server speaks protocol %u.0, without Dropped: evicted nodes "
                             "will not be sent again\n", unsigned(protocol::k_protocol_major));
        warned_dropped_ = true;
      }
      untold_ = std::move(keep);
    }
    protocol::View v;
    v.sequence = ++view_sequence_;
    // One level: the rest of the model follows what this view needs. A cut: only what it needs.
    v.flags = cut_mode_ ? 0u : std::uint32_t(protocol::k_view_prefetch);
    v.camera = camera;
    v.viewport_width = std::uint32_t(width);
    v.viewport_height = std::uint32_t(height);
    v.error_budget_pixels = cut_mode_ ? selection_.sse_pixels : float(o_.sse);
    receiver_->send_view(v);
    view_sent_ = world;
    view_time_ = Clock::now();
    if (!seconds_to_first_view_) seconds_to_first_view_ = std::chrono::duration<double>(view_time_ - t_connect_).count();
    starved_ = false;
  }

  // The caller evicted these nodes. Only a dpserve session evicts (--memory-mb needs --connect).
  void forget(std::vector<std::uint32_t> chunks, bool tell_server) {
    if (dpserve_) dpserve_->forget(std::move(chunks), tell_server);
  }

  std::uint64_t drawn_dps() const {
    std::uint64_t n = 0;
    for (std::uint32_t i : draw_.nodes) n += info_->chunks[i].dp_count;
    return n;
  }

  const Options& o_;
  std::unique_ptr<net::Source> receiver_;
  net::Receiver* dpserve_ = nullptr; // receiver_ when it is a dpserve session (--connect)
  std::optional<protocol::ModelInfo> info_;
  const Clock::time_point t_connect_ = Clock::now();
  const Clock::time_point deadline_ = t_connect_ + std::chrono::milliseconds(std::int64_t(o_.timeout * 1000.0));
  std::vector<net::ReceivedChunk> pending_; // received, not yet added (--chunks-per-frame)
  std::optional<Camera> view_sent_;
  Clock::time_point view_time_;
  std::uint32_t view_sequence_ = 0;
  net::ReceiverStats stats_;
  std::vector<StreamFrame> frames_;
  std::uint64_t bytes_held_ = 0;
  std::optional<double> seconds_to_first_frame_, seconds_to_whole_, seconds_to_complete_;
  // When the first View went out: the server sends no node before it, and it
  // goes with the first frame, after the renderer's start-up.
  std::optional<double> seconds_to_first_view_;
  std::size_t losses_reported_ = 0, damaged_reported_ = 0;
  bool failure_reported_ = false, damage_reported_ = false, source_complete_ = false;
  // Cut mode (a hierarchy, or --memory-mb): what is selected, held and drawn.
  bool cut_mode_ = false, starved_ = false, warned_budget_ = false, warned_dropped_ = false;
  net::MemorySelection selection_;
  std::optional<Camera> selected_for_;
  int selected_height_ = 0;
  std::optional<net::NodeCache> cache_;
  std::vector<bool> in_renderer_;
  net::DrawSet draw_;
  std::vector<std::uint32_t> untold_; // evicted or refused, the server not yet told
  std::uint64_t frame_ = 0, refused_ = 0;
  double worst_ = 0;
};

nlohmann::json Stream::json(const Renderer& renderer) const {
  const net::ReceiverStats r = receiver_->stats();
  const auto optional_json = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  nlohmann::json frames = nlohmann::json::array();
  for (const StreamFrame& f : frames_)
    frames.push_back({{"seconds", f.seconds}, {"bytes_received", f.bytes_received}, {"bytes_held", f.bytes_held},
                      {"chunks", f.chunks}, {"dps", f.dps}, {"worst_error_pixels", f.worst_error_pixels},
                      {"memory_held_bytes", f.memory_held}, {"whole", f.whole}});
  const std::uint64_t raw = renderer.dp_count() * k_raw_dp_bytes;
  nlohmann::json j = {{"connect", o_.connect},
                      {"url", o_.url},
                      {"model", o_.model.empty() ? info_->header.model_name : o_.model},
                      {"state", net::receiver_state_name(receiver_->state())},
                      {"model_dps", info_->header.dp_count},
                      {"model_chunks", info_->chunks.size()},
                      {"bytes_received", r.bytes_received},
                      {"raw_bytes", raw},
                      {"wire_over_raw", raw ? double(r.bytes_received) / double(raw) : 0.0},
                      {"connections", r.connections},
                      {"requests", r.requests},
                      {"losses", r.losses},
                      {"damaged", r.damaged},
                      {"seconds_to_model_info", optional_json(r.seconds_to_model_info)},
                      {"seconds_to_first_chunk", optional_json(r.seconds_to_first_chunk)},
                      {"seconds_to_all_chunks_received", optional_json(r.seconds_to_complete)},
                      {"seconds_to_first_view", optional_json(seconds_to_first_view_)},
                      {"seconds_to_first_frame", optional_json(seconds_to_first_frame_)},
                      {"seconds_to_complete", optional_json(seconds_to_complete_)},
                      {"stream_frames", frames}};
  if (!cut_mode_) return j;
  const Selection& s = selection_.selection;
  j.update({{"cut_mode", true},
            {"sse_pixels", selection_.sse_pixels},
            {"worst_error_pixels", worst_},
            {"cut_nodes", s.cut.size()},
            {"cut_dps", s.dps},
            {"cut_complete", draw_.final},
            {"drawn_nodes", draw_.nodes.size()},
            {"seconds_to_whole", optional_json(seconds_to_whole_)},
            {"memory_budget_bytes", cache_->budget()},
            {"memory_held_bytes", cache_->bytes_held()},
            {"memory_held_max_bytes", cache_->max_bytes_held()},
            {"evictions", cache_->evictions()},
            {"refused", refused_},
            {"chunks_dropped", r.chunks_dropped}});
  return j;
}

// ---- Scene: what is drawn, in which frame, from where -------------------

struct Scene {
  std::optional<Store> store;
  std::unique_ptr<Stream> stream;
  const StoreHeader* header = nullptr; // the store's, or the streamed model's
  std::optional<ReferenceMesh> mesh;
  // Everything the GPU holds is relative to origin (the store's, or drawing a
  // model alone, the one its store would get); lo/hi frame the camera, world.
  glm::dvec3 origin{0.0}, lo{0.0}, hi{0.0};
};

// A mesh input (.ply .off .stl) is its own reference surface; a cloud has none.
void load_mesh_reference(const std::string& path, bool asked, Scene& scene) {
  Result<PointSet> set = load_point_set(path);
  Result<ReferenceMesh> m = set ? reference_from_mesh(set.value(), scene.header ? scene.origin : point_set_origin(set.value()))
                                : Result<ReferenceMesh>(set.error());
  if (!m) {
    if (asked) fail(m.error());
    std::fprintf(stderr, "dpview: no reference path (key 6): %s\n", m.error().describe().c_str());
    return;
  }
  if (!scene.header) scene.origin = point_set_origin(set.value());
  scene.mesh.emplace(std::move(m.value()));
}

// The reference surface is tessellated from a local model only when it can
// be drawn: asked for with --shading reference, or as the extra path (key 6)
// of a window onto a local store. A streamed model is never needed locally.
void load_reference(const Options& o, Scene& scene) {
  const bool asked = o.path == Path::reference;
  if (!asked && (o.headless || o.streaming())) return;
  const std::string name = !o.model.empty() ? o.model : scene.header->model_name;
  if (is_point_set_path(name)) return load_mesh_reference(name, asked, scene);
  Result<Model> model = load_model(name);
  if (!model) {
    if (asked) fail(model.error());
    std::fprintf(stderr, "dpview: no reference path (key 6): %s\n", model.error().describe().c_str());
    return;
  }
  if (!scene.header) scene.origin = model_origin(model.value());
  Result<ReferenceMesh> m = tessellate_model(relative_to(model.value(), scene.origin), o.reference_grid);
  if (!m) fail(m.error());
  scene.mesh.emplace(std::move(m.value()));
}

Scene load_scene(const Options& o) {
  Scene scene;
  if (!o.store.empty()) {
    Result<Store> s = Store::open(o.store);
    if (!s) fail(s.error());
    scene.store.emplace(std::move(s.value()));
    scene.header = &scene.store->view().header();
  }
  if (o.streaming()) {
    scene.stream = std::make_unique<Stream>(o);
    scene.header = &scene.stream->info().header;
  }
  if (scene.header) scene.origin = scene.header->origin;
  load_reference(o, scene);
  // The framing box: the store's (or streamed model's) bounds, else the reference surface's.
  if (scene.header) {
    scene.lo = scene.header->bounds_min;
    scene.hi = scene.header->bounds_max;
  } else if (scene.mesh && !scene.mesh->vertices.empty()) {
    scene.lo = scene.hi = glm::dvec3(scene.mesh->vertices[0].position);
    for (const ReferenceVertex& v : scene.mesh->vertices)
      scene.lo = glm::min(scene.lo, glm::dvec3(v.position)), scene.hi = glm::max(scene.hi, glm::dvec3(v.position));
  }
  scene.lo += scene.origin;
  scene.hi += scene.origin;
  return scene;
}

// The camera of --view (on --up's axis), then --eye, --target and an --up vector.
Camera initial_camera(const Options& o, const Scene& scene) {
  Camera camera;
  const UpAxis axis = parse_up_axis(o.up).value_or(UpAxis::z);
  if (!camera_for_view(o.view, scene.lo, scene.hi, double(o.width) / o.height, camera, axis))
    fail("unknown --view '" + o.view + "'");
  camera.fov_y_degrees = o.fov;
  if (!parse_up_axis(o.up)) camera.up = *parse_vec3(o.up);
  for (auto [text, field, name] : {std::tuple{&o.eye, &camera.eye, "--eye"}, std::tuple{&o.target, &camera.target, "--target"}}) {
    if (text->empty()) continue;
    const std::optional<glm::dvec3> v = parse_vec3(*text);
    if (!v) fail(std::string(name) + " must be three finite numbers x,y,z, got '" + *text + "'");
    *field = *v;
  }
  if (!(glm::length(camera.eye - camera.target) > 0.0) || !(glm::length(glm::cross(camera.target - camera.eye, camera.up)) > 0.0))
    fail("--eye, --target and --up must span a view (eye != target, up not along the view)");
  fit_depth_range(camera, scene.lo, scene.hi);
  return camera;
}

// Every node of the store into the renderer: a single level is drawn whole,
// a hierarchy by its cut (draw_local_cut, every frame).
void add_store_chunks(const Scene& scene, Renderer& renderer) {
  if (!scene.store) return;
  std::vector<DifferentialPoint> dps;
  const StoreView& view = scene.store->view();
  for (std::size_t i = 0; i < view.chunks().size(); ++i) {
    check(dp::decode_chunk(view, i, dps));
    check(renderer.add_chunk(view.chunks()[i].chunk_id, view.chunks()[i], dps));
  }
}

// Of a local hierarchy, the cut at --sse (as a View would carry it, a float):
// drawn alone. Returns its worst projected error in pixels (0 for one level).
double draw_local_cut(const Options& o, const Scene& scene, Renderer& renderer, const Camera& camera, int height) {
  if (!scene.store || !draws_cut(*scene.header)) return 0.0;
  const std::span<const ChunkInfo> nodes = scene.store->view().chunks();
  SelectionParams params;
  params.sse_pixels = double(float(o.sse));
  const Selection cut = select_nodes(nodes, camera, height, params);
  renderer.set_drawn(chunk_ids(nodes, cut.cut));
  return cut.worst_error_pixels;
}

// ---- Controls: what the window's input does -----------------------------

struct Controls {
  double orbit_x = 0.0, orbit_y = 0.0;
  bool dragging = false;
  bool moving_light = false;

  // Keys 1-6 pick a path (6, the reference, only when there is one), l the
  // light mode, m the moving light; drag orbits, the wheel zooms.
  void apply(const WindowInput& in, bool have_reference, FrameSettings& settings, Camera& camera) {
    for (char key : in.keys) {
      if (key >= '1' && key <= '6' && (key != '6' || have_reference)) settings.path = Path(key - '1');
      if (key == 'l') settings.light = LightMode((int(settings.light) + 1) % 3);
      if (key == 'm') moving_light = !moving_light;
    }
    const glm::dvec3 offset = camera.eye - camera.target;
    if (in.left_button && dragging) {
      const double dx = (in.cursor_x - orbit_x) * 0.01, dy = (in.cursor_y - orbit_y) * 0.01;
      const glm::dvec3 right = glm::normalize(glm::cross(-offset, camera.up));
      glm::dvec3 turned = glm::dvec3(glm::rotate(glm::dmat4(1.0), -dx, camera.up) * glm::dvec4(offset, 0.0));
      const glm::dvec3 tilted = glm::dvec3(glm::rotate(glm::dmat4(1.0), -dy, right) * glm::dvec4(turned, 0.0));
      if (std::fabs(glm::dot(glm::normalize(tilted), glm::normalize(camera.up))) < 0.99) turned = tilted;
      camera.eye = camera.target + turned;
    }
    dragging = in.left_button;
    orbit_x = in.cursor_x;
    orbit_y = in.cursor_y;
    if (in.scroll != 0.0) camera.eye = camera.target + (camera.eye - camera.target) * std::pow(0.9, in.scroll);
  }
};

// Frames per second over the last second of frames.
class FrameRate {
public:
  double tick() {
    const Clock::time_point now = Clock::now();
    times_.push_back(now);
    while (times_.size() > 2 && now - times_.front() > std::chrono::seconds(1)) times_.pop_front();
    const double span = std::chrono::duration<double>(now - times_.front()).count();
    return span > 0.0 ? double(times_.size() - 1) / span : 0.0;
  }

private:
  std::deque<Clock::time_point> times_;
};

std::string window_title(const Options& o, const Scene& scene, const Renderer& renderer, const FrameSettings& settings,
                         const FrameStats& last, double fps, double worst_error_pixels) {
  char text[512];
  std::string held;
  if (scene.stream) {
    const std::uint64_t total = scene.header->dp_count;
    std::snprintf(text, sizeof text, "%s: %.1f KB received, %llu of %llu DPs held (%.0f%%)%s - ",
                  (o.model.empty() ? scene.header->model_name : o.model).c_str(),
                  scene.stream->bytes_received() / 1e3, static_cast<unsigned long long>(renderer.dp_count()),
                  static_cast<unsigned long long>(total),
                  total ? 100.0 * double(renderer.dp_count()) / double(total) : 100.0,
                  scene.stream->connection_lost() ? " (connection lost)" : "");
    held = text;
  }
  // Of a cut: the level of detail reached, and (streaming) the memory held.
  if (scene.stream && scene.stream->cut_mode()) {
    std::snprintf(text, sizeof text, "worst error %.2f px, %.1f MiB held - ", worst_error_pixels,
                  double(scene.stream->memory_held()) / (1024.0 * 1024.0));
    held += text;
  } else if (!scene.stream && scene.header && draws_cut(*scene.header)) {
    std::snprintf(text, sizeof text, "worst error %.2f px - ", worst_error_pixels);
    held += text;
  }
  std::snprintf(text, sizeof text, "dpview: %s%s, %s light - %llu drawn, %.1f fps, %.1f ms (GPU %.1f ms)", held.c_str(),
                path_name(settings.path), light_mode_name(settings.light),
                static_cast<unsigned long long>(last.primitives_drawn), fps, last.cpu_ms, last.gpu_ms);
  return text;
}

// ---- Outputs --------------------------------------------------------------

// More frames than this and --progress-dir writes no strip (it would be too wide to look at),
// nor more than a PNG's widest side holds (8 frames at 1920 pixels).
constexpr std::size_t k_max_strip_frames = 16;
std::size_t max_strip_frames(int width) {
  return std::min(k_max_strip_frames, std::size_t(k_max_image_side / std::max(width, 1)));
}

// Images side by side, top-aligned, on a transparent background.
Image side_by_side(const std::vector<Image>& images) {
  Image out;
  for (const Image& i : images) out.width += i.width, out.height = std::max(out.height, i.height);
  out.rgba.assign(std::size_t(out.width) * out.height * 4, 0);
  int x0 = 0;
  for (const Image& i : images) {
    for (int y = 0; y < i.height; ++y)
      std::copy_n(i.rgba.begin() + std::ptrdiff_t(y) * i.width * 4, std::size_t(i.width) * 4,
                  out.rgba.begin() + (std::ptrdiff_t(y) * out.width + x0) * 4);
    x0 += i.width;
  }
  return out;
}

struct Outputs {
  std::vector<double> gpu_ms, cpu_ms;
  FrameStats last;
  std::vector<Image> strip;
  bool strip_full = false;

  void frame(const Options& o, Renderer& renderer, const FrameStats& stats, int index, bool windowed) {
    last = stats;
    gpu_ms.push_back(stats.gpu_ms);
    cpu_ms.push_back(stats.cpu_ms);
    if (o.progress_dir.empty()) return;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", index);
    Image picture = renderer.read_color();
    check(write_png((std::filesystem::path(o.progress_dir) / name).string(), picture));
    if (windowed || strip_full) return;
    strip_full = strip.size() == max_strip_frames(picture.width);
    if (strip_full) strip.clear();
    else strip.push_back(std::move(picture));
  }

  void write(const Options& o, const Scene& scene, Renderer& renderer, const FrameSettings& settings, int width,
             int height, double load_seconds) const {
    if (!o.out.empty()) check(write_png(o.out, renderer.read_color()));
    if (!strip.empty()) check(write_png((std::filesystem::path(o.progress_dir) / "strip.png").string(), side_by_side(strip)));
    if (!o.normals_out.empty()) {
      Result<NormalImage> normals = renderer.read_normals();
      if (!normals) fail(normals.error());
      check(write_pfm(o.normals_out, normals.value()));
    }
    if (o.stats.empty()) return;
    nlohmann::json j = frame_json(renderer, settings, load_seconds);
    j["width"] = width;
    j["height"] = height;
    if (scene.stream) j.update(scene.stream->json(renderer));
    std::ofstream out(o.stats);
    out << j.dump(2) << "\n";
    if (!out) fail(o.stats + ": cannot write statistics");
  }

  nlohmann::json frame_json(const Renderer& renderer, const FrameSettings& settings, double load_seconds) const {
    const double gpu = median(gpu_ms), cpu = median(cpu_ms);
    return {{"path", path_name(settings.path)},
            {"light", light_mode_name(settings.light)},
            {"frames", gpu_ms.size()},
            {"dps", renderer.dp_count()},
            {"chunks", renderer.chunk_count()},
            {"primitives_drawn", last.primitives_drawn},
            {"chunks_drawn", last.chunks_drawn},
            {"chunks_outside_frustum", last.chunks_outside_frustum},
            {"chunks_facing_away", last.chunks_facing_away},
            {"gpu_ms_median", gpu},
            {"cpu_ms_median", cpu},
            {"gpu_ms", gpu_ms},
            {"cpu_ms", cpu_ms},
            {"primitives_per_second", gpu > 0.0 ? double(last.primitives_drawn) / (gpu * 1e-3) : 0.0},
            {"load_seconds", load_seconds},
            {"renderer", renderer.gl_description()}};
  }
};

// ---- The frame loop --------------------------------------------------------

int run(Options& o) {
  const auto t_load = Clock::now();
  Scene scene = load_scene(o);
  Camera camera = initial_camera(o, scene);
  std::optional<glm::dvec3> fixed_light;
  if (!o.light_position.empty() && !(fixed_light = parse_vec3(o.light_position)))
    fail("--light-position must be x,y,z, got '" + o.light_position + "'");

  std::unique_ptr<HeadlessContext> headless;
  std::unique_ptr<Window> window;
  if (o.headless) {
    Result<std::unique_ptr<HeadlessContext>> c = HeadlessContext::create();
    if (!c) fail(c.error());
    headless = std::move(c.value());
  } else {
    Result<std::unique_ptr<Window>> w = Window::create(o.width, o.height, "dpview");
    if (!w) fail(w.error());
    window = std::move(w.value());
  }
  RendererConfig config;
  config.normal_map_count = o.maps;
  config.normal_map_size = o.map_size;
  if (scene.header) config.epsilon = scene.header->epsilon;
  Result<std::unique_ptr<Renderer>> created = Renderer::create(config);
  if (!created) fail(created.error());
  Renderer& renderer = *created.value();
  add_store_chunks(scene, renderer);
  if (scene.mesh) check(renderer.set_reference(*scene.mesh));
  const double load_seconds = std::chrono::duration<double>(Clock::now() - t_load).count();

  FrameSettings settings;
  settings.path = o.path;
  settings.light = o.light_mode;
  settings.shininess = o.shininess;
  settings.write_normals = !o.normals_out.empty();
  Controls controls;
  controls.moving_light = o.moving_light;
  FrameRate rate;
  Outputs outputs;
  int width = o.width, height = o.height, exit_status = 0;
  // Headless streaming draws until the model is complete unless --frames caps it.
  const bool frame_limit = (!window && !scene.stream) || o.frames_given;
  for (int frame = 0; (!frame_limit || frame < o.frames) && !(window && window->should_close()); ++frame) {
    if (window) {
      const WindowInput in = window->poll();
      if (in.escape) break;
      controls.apply(in, scene.mesh.has_value(), settings, camera);
      fit_depth_range(camera, scene.lo, scene.hi);
      if (in.framebuffer_width > 0 && in.framebuffer_height > 0) {
        width = in.framebuffer_width;
        height = in.framebuffer_height;
        camera.aspect = double(width) / height;
      }
    }
    if (o.orbit != 0.0 && frame > 0) {
      camera.eye = camera.target + glm::dvec3(glm::rotate(glm::dmat4(1.0), glm::radians(o.orbit), camera.up) *
                                              glm::dvec4(camera.eye - camera.target, 0.0));
      fit_depth_range(camera, scene.lo, scene.hi);
    }
    if (scene.stream) scene.stream->update(renderer, camera, scene.origin, width, height);
    const Camera drawn = relative_camera(camera, scene.origin);
    const double local_worst = draw_local_cut(o, scene, renderer, drawn, height);
    settings.light_position = fixed_light ? glm::vec3(*fixed_light - scene.origin)
                                          : frame_light_position(drawn, frame, controls.moving_light);
    Result<FrameStats> stats = renderer.draw(drawn, settings, width, height);
    if (!stats) fail(stats.error());
    outputs.frame(o, renderer, stats.value(), frame, window != nullptr);
    const bool stop = scene.stream && scene.stream->after_frame(renderer, window != nullptr, exit_status);
    if (window) {
      renderer.present(width, height);
      window->swap_buffers();
      window->set_title(window_title(o, scene, renderer, settings, outputs.last, rate.tick(),
                                     scene.stream ? scene.stream->worst_error_pixels() : local_worst));
    }
    if (stop) break;
  }
  if (scene.stream) scene.stream->stop();
  outputs.write(o, scene, renderer, settings, width, height, load_seconds);
  return exit_status;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"Render differential points from a .dps store, a splat baseline, or a model's exact surface.\n"
               "Headless (EGL, no display server) writes PNG files; otherwise a window opens (needs X, e.g. xvfb-run).\n"
               "Exit status: 0 done, 1 error (or a lost stream), 2 timed out, 3 drawn without the damaged nodes refused (--url)."};
  Options o;
  add_options(app, o);
  CLI11_PARSE(app, argc, argv);
  o.frames_given = app.get_option("--frames")->count() > 0;
  try {
    validate(o);
    return run(o);
  } catch (const Failure& f) {
    std::fprintf(stderr, "dpview: error: %s\n", f.message.c_str());
    return 1;
  }
}
