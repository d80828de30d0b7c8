// dpview: draws a DP store (or a model's exact surface) with any render path,
// headless into PNG files or in a window with an orbit camera. With --connect
// it streams the model from a dpserve instead: a network thread receives and
// decodes chunks, and every frame adds what arrived and draws what it holds.
#include <dp/camera.hpp>
#include <dp/codec.hpp>
#include <dp/model_io.hpp>
#include <dp/net/endpoint.hpp>
#include <dp/net/receiver.hpp>
#include <dp/render/frame_timing.hpp>
#include <dp/render/gl_context.hpp>
#include <dp/render/image.hpp>
#include <dp/render/reference_mesh.hpp>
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

int fail(const Error& e) {
  std::fprintf(stderr, "dpview: error: %s\n", e.describe().c_str());
  return 1;
}

int usage_error(const std::string& message) {
  std::fprintf(stderr, "dpview: error: %s\n", message.c_str());
  return 1;
}

std::optional<glm::dvec3> parse_vec3(const std::string& text) {
  glm::dvec3 v;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v.x, &v.y, &v.z, &tail) != 3) return std::nullopt;
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return std::nullopt;
  return v;
}

bool same_camera(const Camera& a, const Camera& b) {
  return a.eye == b.eye && a.target == b.target && a.up == b.up && a.fov_y_degrees == b.fov_y_degrees &&
         a.aspect == b.aspect;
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

// One frame of a streamed session, for --stats.
struct StreamFrame {
  double seconds = 0; // since the receiver started
  std::uint64_t bytes_received = 0;
  std::uint64_t bytes_held = 0; // payload bytes of the chunks drawn: what the picture is made of
  std::size_t chunks = 0;
  std::uint64_t dps = 0;
};

// More frames than this and --progress-dir writes no strip (it would be too wide to look at).
constexpr std::size_t k_max_strip_frames = 16;

struct Options {
  std::string store, model, out, stats, normals_out, size = "800x600", shading = "dp", light = "both";
  std::string eye, target, up, view = "three-quarter", light_position;
  std::string connect, progress_dir;
  double fov = 40.0, timeout = 60.0;
  int frames = 1, maps = 256, map_size = 32, reference_grid = 96, chunks_per_frame = 0;
  float shininess = 32.0f;
  bool headless = false, moving_light = false, reconnect = false;
};

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"Render differential points from a .dps store, a splat baseline, or a model's exact surface.\n"
               "Headless (EGL, no display server) writes PNG files; otherwise a window opens (needs X, e.g. xvfb-run)."};
  Options o;
  app.add_option("--store", o.store, "DP store (.dps) to draw");
  app.add_option("--connect", o.connect, "stream the model from a dpserve at HOST:PORT instead of a local store");
  app.add_option("--model", o.model,
                 "with --connect: the served model's name; otherwise the model for the reference path "
                 "(built-in name or .bpt/.obj; default: the store's model)");
  app.add_flag("--reconnect", o.reconnect, "with --connect: retry a lost connection with backoff");
  app.add_option("--timeout", o.timeout, "with --connect: give up after this many seconds (headless) or "
                                         "on connecting (window)")
      ->capture_default_str()->check(CLI::Range(0.1, 86400.0));
  app.add_option("--chunks-per-frame", o.chunks_per_frame,
                 "with --connect: add at most this many received chunks per frame (0: all; shows the "
                 "progression on a fast link)")
      ->capture_default_str()->check(CLI::Range(0, 1000000));
  app.add_option("--progress-dir", o.progress_dir,
                 "write every frame as DIR/frame_NNNN.png (and, headless, up to 16 frames side by side as DIR/strip.png)");
  app.add_flag("--headless", o.headless, "render without a window (EGL surfaceless)");
  app.add_option("--out", o.out, "PNG file for the last frame (headless)");
  app.add_option("--size", o.size, "frame size WxH")->capture_default_str();
  app.add_option("--shading", o.shading, "render path: dp, dp-analytic, square, rect, ellipse, reference")
      ->capture_default_str();
  app.add_option("--light", o.light, "light mode: diffuse, specular, both")->capture_default_str();
  app.add_option("--view", o.view, "canonical view: front, back, left, right, top, bottom, three-quarter")
      ->capture_default_str();
  app.add_option("--eye", o.eye, "camera position x,y,z, world coordinates (overrides the view's)");
  app.add_option("--target", o.target, "point looked at x,y,z, world coordinates");
  app.add_option("--up", o.up, "up direction x,y,z");
  app.add_option("--fov", o.fov, "vertical field of view, degrees")->capture_default_str()->check(CLI::Range(1.0, 170.0));
  app.add_option("--light-position", o.light_position, "point light x,y,z, world coordinates (default: above right of the eye)");
  app.add_flag("--moving-light", o.moving_light, "turn the light 10 degrees about the view's up axis every frame");
  app.add_option("--shininess", o.shininess, "Blinn-Phong exponent")->capture_default_str()->check(CLI::Range(1.0, 10000.0));
  CLI::Option* frames_option =
      app.add_option("--frames", o.frames, "frames to draw (timings are their median); a window stays open until closed unless given")
          ->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--stats", o.stats, "write frame statistics as JSON to this file");
  app.add_option("--normals-out", o.normals_out, "write the last frame's world normals as a float PFM file");
  app.add_option("--maps", o.maps, "normal maps (rho values)")->capture_default_str()->check(CLI::Range(2, 2048));
  app.add_option("--map-size", o.map_size, "normal map texels per side")->capture_default_str()->check(CLI::Range(2, 1024));
  app.add_option("--reference-grid", o.reference_grid, "reference tessellation: quads per patch side")
      ->capture_default_str()->check(CLI::Range(1, 4096));
  CLI11_PARSE(app, argc, argv);

  int width = 0, height = 0;
  char tail = 0;
  if (std::sscanf(o.size.c_str(), "%dx%d%c", &width, &height, &tail) != 2 || width < 1 || height < 1 ||
      width > k_max_image_side || height > k_max_image_side)
    return usage_error("--size must be WxH with 1.." + std::to_string(k_max_image_side) + ", got '" + o.size + "'");
  const std::optional<Path> path = parse_path(o.shading);
  if (!path) return usage_error("unknown --shading '" + o.shading + "' (dp, dp-analytic, square, rect, ellipse, reference)");
  const std::optional<LightMode> light = parse_light_mode(o.light);
  if (!light) return usage_error("unknown --light '" + o.light + "' (diffuse, specular, both)");
  const bool streaming = !o.connect.empty();
  if (streaming && !o.store.empty()) return usage_error("give --store or --connect, not both");
  if (streaming && o.model.empty()) return usage_error("--connect needs --model NAME (the served model)");
  if (o.store.empty() && o.model.empty()) return usage_error("give --store FILE.dps and/or --model MODEL");
  if (*path != Path::reference && o.store.empty() && !streaming)
    return usage_error("--shading " + o.shading + " needs --store or --connect");
  if (o.headless && o.out.empty() && o.stats.empty() && o.normals_out.empty() && o.progress_dir.empty())
    return usage_error("--headless needs --out, --stats, --normals-out or --progress-dir");
  if (!o.progress_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.progress_dir, ec);
    if (ec) return usage_error("--progress-dir " + o.progress_dir + ": " + ec.message());
  }

  const auto t_load = Clock::now();
  std::optional<Store> store;
  const StoreHeader* header = nullptr; // the store's, or the streamed model's
  std::string reference_model = o.model;
  if (!o.store.empty()) {
    Result<Store> s = Store::open(o.store);
    if (!s) return fail(s.error());
    store.emplace(std::move(s.value()));
    header = &store->view().header();
    if (reference_model.empty()) reference_model = header->model_name;
  }

  // Streaming: the camera is framed on the model's bounds, so wait (bounded)
  // for the ModelInfo before anything else.
  std::unique_ptr<net::Receiver> receiver;
  std::optional<protocol::ModelInfo> info;
  const Clock::time_point t_connect = Clock::now();
  const Clock::time_point deadline = t_connect + std::chrono::milliseconds(std::int64_t(o.timeout * 1000.0));
  if (streaming) {
    net::ReceiverOptions ro;
    if (!net::parse_endpoint(o.connect, ro.host, ro.port))
      return usage_error("--connect must be HOST:PORT, got '" + o.connect + "'");
    ro.model = o.model;
    ro.agent = "dpview";
    ro.reconnect = o.reconnect;
    receiver = std::make_unique<net::Receiver>(ro);
    receiver->start();
    while (!(info = receiver->model_info())) {
      if (receiver->state() == net::ReceiverState::failed)
        return usage_error("cannot stream '" + o.model + "' from " + o.connect + ": " + receiver->error());
      if (Clock::now() > deadline) {
        char seconds[32];
        std::snprintf(seconds, sizeof seconds, "%g", o.timeout);
        const std::vector<std::string> losses = receiver->stats().losses;
        return usage_error("no answer from " + o.connect + " for '" + o.model + "' within " + seconds + " s" +
                           (losses.empty() ? "" : " (last: " + losses.back() + ")"));
      }
      receiver->chunks().wait(std::chrono::milliseconds(50));
    }
    header = &info->header;
    reference_model = header->model_name;
  }

  // Everything the GPU holds is relative to the store's origin (or, drawing a
  // model alone, to the one its store would get); the camera stays in world
  // coordinates, in double, and is moved into that frame for every frame drawn.
  glm::dvec3 origin = header ? header->origin : glm::dvec3(0.0);
  std::optional<ReferenceMesh> mesh;
  if (*path == Path::reference || (!o.headless && !reference_model.empty())) {
    // In a window the reference is an extra path to switch to: a streamed
    // model whose source the client cannot load just goes without it.
    Result<Model> model = load_model(reference_model);
    if (model && !header) origin = model_origin(model.value());
    Result<ReferenceMesh> m = model ? tessellate_model(relative_to(model.value(), origin), o.reference_grid)
                                    : Result<ReferenceMesh>(model.error());
    if (m) mesh.emplace(std::move(m.value()));
    else if (*path == Path::reference || !streaming) return fail(m.error());
  }

  // The framing box, in world coordinates: the store's (or streamed model's)
  // bounds, else the reference surface's, moved by the origin.
  glm::dvec3 lo(0.0), hi(0.0);
  if (header) {
    lo = header->bounds_min;
    hi = header->bounds_max;
  } else if (mesh && !mesh->vertices.empty()) {
    lo = hi = glm::dvec3(mesh->vertices[0].position);
    for (const ReferenceVertex& v : mesh->vertices) lo = glm::min(lo, glm::dvec3(v.position)), hi = glm::max(hi, glm::dvec3(v.position));
  }
  lo += origin;
  hi += origin;
  Camera camera;
  if (!camera_for_view(o.view, lo, hi, double(width) / height, camera))
    return usage_error("unknown --view '" + o.view + "'");
  camera.fov_y_degrees = o.fov;
  for (auto [text, field, name] : {std::tuple{&o.eye, &camera.eye, "--eye"}, std::tuple{&o.target, &camera.target, "--target"},
                                   std::tuple{&o.up, &camera.up, "--up"}}) {
    if (text->empty()) continue;
    const std::optional<glm::dvec3> v = parse_vec3(*text);
    if (!v) return usage_error(std::string(name) + " must be three finite numbers x,y,z, got '" + *text + "'");
    *field = *v;
  }
  if (!(glm::length(camera.eye - camera.target) > 0.0) || !(glm::length(glm::cross(camera.target - camera.eye, camera.up)) > 0.0))
    return usage_error("--eye, --target and --up must span a view (eye != target, up not along the view)");
  fit_depth_range(camera, lo, hi);
  std::optional<glm::dvec3> fixed_light;
  if (!o.light_position.empty()) {
    fixed_light = parse_vec3(o.light_position);
    if (!fixed_light) return usage_error("--light-position must be x,y,z, got '" + o.light_position + "'");
  }

  std::unique_ptr<HeadlessContext> headless;
  std::unique_ptr<Window> window;
  if (o.headless) {
    Result<std::unique_ptr<HeadlessContext>> c = HeadlessContext::create();
    if (!c) return fail(c.error());
    headless = std::move(c.value());
  } else {
    Result<std::unique_ptr<Window>> w = Window::create(width, height, "dpview");
    if (!w) return fail(w.error());
    window = std::move(w.value());
  }
  RendererConfig config;
  config.normal_map_count = o.maps;
  config.normal_map_size = o.map_size;
  if (header) config.epsilon = header->epsilon;
  Result<std::unique_ptr<Renderer>> created = Renderer::create(config);
  if (!created) return fail(created.error());
  Renderer& renderer = *created.value();
  if (store) {
    std::vector<DifferentialPoint> dps;
    const StoreView& view = store->view();
    for (std::size_t i = 0; i < view.chunks().size(); ++i) {
      if (Status s = dp::decode_chunk(view, i, dps); !s) return fail(s.error());
      if (Status s = renderer.add_chunk(view.chunks()[i].chunk_id, view.chunks()[i], dps); !s) return fail(s.error());
    }
  }
  if (mesh)
    if (Status s = renderer.set_reference(*mesh); !s) return fail(s.error());
  const double load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_load).count();

  FrameSettings settings;
  settings.path = *path;
  settings.light = *light;
  settings.shininess = o.shininess;
  settings.write_normals = !o.normals_out.empty();
  std::vector<double> gpu_ms, cpu_ms;
  FrameStats last;
  bool moving_light = o.moving_light;
  double orbit_x = 0.0, orbit_y = 0.0;
  bool dragging = false;
  // Headless streaming draws until the model is complete unless --frames caps it.
  const bool frame_limit = (!window && !streaming) || frames_option->count() > 0;
  int exit_status = 0;
  std::vector<net::ReceivedChunk> pending; // received, not yet added (--chunks-per-frame)
  std::optional<Camera> view_sent;
  std::uint32_t view_sequence = 0;
  std::vector<StreamFrame> stream_frames;
  std::uint64_t bytes_held = 0;
  std::optional<double> seconds_to_first_frame, seconds_to_complete;
  std::size_t losses_reported = 0;
  bool failure_reported = false;
  std::vector<Image> strip;
  bool strip_full = false;
  for (int frame = 0; (!frame_limit || frame < o.frames) && !(window && window->should_close()); ++frame) {
    if (window) {
      const WindowInput in = window->poll();
      if (in.escape) break;
      for (char key : in.keys) {
        if (key >= '1' && key <= '6') settings.path = Path(key - '1');
        if (key == 'l') settings.light = LightMode((int(settings.light) + 1) % 3);
        if (key == 'm') moving_light = !moving_light;
      }
      if (settings.path == Path::reference && !mesh) settings.path = Path::dp;
      if (!store && settings.path != Path::reference) settings.path = Path::reference;
      // Orbit: drag turns the eye about the target; the wheel moves it closer or farther.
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
      fit_depth_range(camera, lo, hi);
      if (in.framebuffer_width > 0 && in.framebuffer_height > 0) {
        width = in.framebuffer_width;
        height = in.framebuffer_height;
        camera.aspect = double(width) / height;
      }
    }
    net::ReceiverStats rstats;
    if (receiver) {
      // Draining never blocks: take() only swaps a vector under the queue's lock.
      for (net::ReceivedChunk& c : receiver->chunks().take()) pending.push_back(std::move(c));
      const std::size_t n = o.chunks_per_frame > 0 ? std::min<std::size_t>(pending.size(), o.chunks_per_frame) : pending.size();
      for (std::size_t i = 0; i < n; ++i) {
        if (Status s = renderer.add_chunk(pending[i].info.chunk_id, pending[i].info, pending[i].dps); !s) return fail(s.error());
        bytes_held += pending[i].info.payload_bytes;
      }
      pending.erase(pending.begin(), pending.begin() + std::ptrdiff_t(n));
      if (!view_sent || !same_camera(*view_sent, camera)) {
        protocol::View v;
        v.sequence = ++view_sequence;
        v.flags = protocol::k_view_prefetch; // the rest of the model follows what this view needs
        v.camera = relative_camera(camera, origin);
        v.viewport_width = std::uint32_t(width);
        v.viewport_height = std::uint32_t(height);
        receiver->send_view(v);
        view_sent = camera;
      }
      rstats = receiver->stats();
      for (; losses_reported < rstats.losses.size(); ++losses_reported)
        std::fprintf(stderr, "dpview: connection to %s lost (%s); reconnecting\n", o.connect.c_str(),
                     rstats.losses[losses_reported].c_str());
    }
    const Camera drawn = relative_camera(camera, origin);
    settings.light_position = fixed_light ? glm::vec3(*fixed_light - origin) : frame_light_position(drawn, frame, moving_light);
    Result<FrameStats> stats = renderer.draw(drawn, settings, width, height);
    if (!stats) return fail(stats.error());
    last = stats.value();
    gpu_ms.push_back(last.gpu_ms);
    cpu_ms.push_back(last.cpu_ms);
    if (!o.progress_dir.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.png", frame);
      Image picture = renderer.read_color();
      if (Status s = write_png((std::filesystem::path(o.progress_dir) / name).string(), picture); !s) return fail(s.error());
      if (!window && !strip_full) {
        strip_full = strip.size() == k_max_strip_frames;
        if (strip_full) strip.clear();
        else strip.push_back(std::move(picture));
      }
    }
    bool model_complete = false;
    if (receiver) {
      const double now = std::chrono::duration<double>(Clock::now() - t_connect).count();
      stream_frames.push_back({now, rstats.bytes_received, bytes_held, renderer.chunk_count(), renderer.dp_count()});
      if (!seconds_to_first_frame && renderer.dp_count() > 0) seconds_to_first_frame = now;
      model_complete = renderer.chunk_count() == info->chunks.size();
      if (model_complete && !seconds_to_complete) seconds_to_complete = now;
      if (!model_complete && pending.empty() && receiver->state() == net::ReceiverState::failed && !failure_reported) {
        std::fprintf(stderr, "dpview: error: connection to %s lost: %s; holding %zu of %zu chunks%s\n", o.connect.c_str(),
                     receiver->error().c_str(), renderer.chunk_count(), info->chunks.size(),
                     o.reconnect ? "" : " (--reconnect retries)");
        failure_reported = true;
        exit_status = 1;
        if (!window) break;
      }
      if (!window && !model_complete && Clock::now() > deadline) {
        std::fprintf(stderr, "dpview: error: timed out after %g s holding %zu of %zu chunks\n", o.timeout,
                     renderer.chunk_count(), info->chunks.size());
        exit_status = 2;
        break;
      }
      if (!window && model_complete) break;
      // Headless, nothing new to draw yet: wait for the network (bounded) rather than redraw the same picture.
      if (!window && pending.empty() && !model_complete) receiver->chunks().wait(std::chrono::milliseconds(100));
    }
    if (window) {
      renderer.present(width, height);
      window->swap_buffers();
      char title[384];
      std::string held;
      if (receiver) {
        char text[160];
        std::snprintf(text, sizeof text, "%s: %.1f KB received, %.0f%% held%s - ", o.model.c_str(),
                      rstats.bytes_received / 1e3,
                      header->dp_count ? 100.0 * double(renderer.dp_count()) / double(header->dp_count) : 100.0,
                      failure_reported ? " (connection lost)" : "");
        held = text;
      }
      std::snprintf(title, sizeof title, "dpview: %s%s, %s light - %llu drawn, %.1f ms (GPU %.1f ms)", held.c_str(),
                    path_name(settings.path), light_mode_name(settings.light),
                    static_cast<unsigned long long>(last.primitives_drawn), last.cpu_ms, last.gpu_ms);
      window->set_title(title);
    }
  }

  if (receiver) receiver->stop();
  if (!o.out.empty())
    if (Status s = write_png(o.out, renderer.read_color()); !s) return fail(s.error());
  if (!strip.empty())
    if (Status s = write_png((std::filesystem::path(o.progress_dir) / "strip.png").string(), side_by_side(strip)); !s)
      return fail(s.error());
  if (!o.normals_out.empty()) {
    Result<NormalImage> normals = renderer.read_normals();
    if (!normals) return fail(normals.error());
    if (Status s = write_pfm(o.normals_out, normals.value()); !s) return fail(s.error());
  }
  if (!o.stats.empty()) {
    const double gpu = median(gpu_ms), cpu = median(cpu_ms);
    nlohmann::json j = {
        {"path", path_name(settings.path)},
        {"light", light_mode_name(settings.light)},
        {"width", width},
        {"height", height},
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
        {"renderer", renderer.gl_description()},
    };
    if (receiver) {
      const net::ReceiverStats r = receiver->stats();
      const auto optional_json = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
      nlohmann::json frames = nlohmann::json::array();
      for (const StreamFrame& f : stream_frames)
        frames.push_back({{"seconds", f.seconds}, {"bytes_received", f.bytes_received}, {"bytes_held", f.bytes_held},
                          {"chunks", f.chunks}, {"dps", f.dps}});
      j["connect"] = o.connect;
      j["model"] = o.model;
      j["state"] = net::receiver_state_name(receiver->state());
      j["model_dps"] = header->dp_count;
      j["model_chunks"] = info->chunks.size();
      j["bytes_received"] = r.bytes_received;
      j["raw_bytes"] = renderer.dp_count() * k_raw_dp_bytes;
      j["wire_over_raw"] = renderer.dp_count() ? double(r.bytes_received) / double(renderer.dp_count() * k_raw_dp_bytes) : 0.0;
      j["connections"] = r.connections;
      j["losses"] = r.losses;
      j["seconds_to_model_info"] = optional_json(r.seconds_to_model_info);
      j["seconds_to_first_chunk"] = optional_json(r.seconds_to_first_chunk);
      j["seconds_to_all_chunks_received"] = optional_json(r.seconds_to_complete);
      j["seconds_to_first_frame"] = optional_json(seconds_to_first_frame);
      j["seconds_to_complete"] = optional_json(seconds_to_complete);
      j["stream_frames"] = frames;
    }
    std::ofstream out(o.stats);
    out << j.dump(2) << "\n";
    if (!out) return fail(make_error(ErrorCode::io, o.stats + ": cannot write statistics"));
  }
  return exit_status;
}
