#include "dpbench_paper.hpp"

#include <dp/camera.hpp>
#include <dp/codec.hpp>
#include <dp/codec_dpq.hpp>
#include <dp/model_io.hpp>
#include <dp/render/frame_timing.hpp>
#include <dp/render/gl_context.hpp>
#include <dp/render/image_compare.hpp>
#include <dp/render/reference_mesh.hpp>
#include <dp/render/renderer.hpp>
#include <dp/sampling.hpp>
#include <dp/simplify.hpp>
#include <dp/store.hpp>
#include <dp/store_builder.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace dp::bench {
namespace {

using namespace dp::render;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

constexpr int k_width = 800, k_height = 600;
constexpr const char* k_view = "three-quarter";
constexpr int k_reference_grid = 96; // dpview's default tessellation of the exact surface
// Storage of a splat: position, normal, radius, RGB (the paper's DP is k_raw_dp_bytes = 62).
constexpr std::uint64_t k_splat_bytes = 31;
const Path k_paths[] = {Path::dp, Path::dp_analytic, Path::square, Path::rect, Path::ellipse};
const Path k_splats[] = {Path::square, Path::rect, Path::ellipse};

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fixed(double v, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

std::string general(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// Space-separated, as run.json and the plot titles list settings.
template <class T, class F>
std::string joined(const std::vector<T>& items, F format) {
  std::string s;
  for (const T& item : items) s += (s.empty() ? "" : " ") + format(item);
  return s;
}

void progress(const std::string& line) { std::fprintf(stderr, "dpbench: %s\n", line.c_str()); }

std::string csv_line(const std::vector<std::string>& cells) {
  std::string s;
  for (std::size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
  return s + "\n";
}

// A result table: written as CSV and repeated in summary.md.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  std::string csv() const {
    std::string s = csv_line(header);
    for (const auto& r : rows) s += csv_line(r);
    return s;
  }
  std::string markdown() const {
    std::string s;
    const auto line = [&s](const std::vector<std::string>& cells) {
      s += "|";
      for (const std::string& c : cells) s += " " + c + " |";
      s += "\n";
    };
    line(header);
    s += "|";
    for (std::size_t i = 0; i < header.size(); ++i) s += "---|";
    s += "\n";
    for (const auto& r : rows) line(r);
    return s;
  }
};

Status write_text(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) return make_error(ErrorCode::io, path.string() + ": cannot write");
  return {};
}

// Sampled (and maybe simplified) DPs of a model, timed as dpbuild times them.
struct Sampled {
  SampledModel dps;
  double seconds_sample = 0, seconds_simplify = 0;
};

Result<Sampled> sample(const Model& model, int grid, double epsilon, double delta, bool simplified) {
  SamplingParams params;
  params.grid = grid;
  params.epsilon = epsilon;
  params.delta = delta;
  Sampled s;
  const Clock::time_point t_sample = Clock::now();
  Result<SampledModel> sampled = sample_model(model, params);
  if (!sampled) return sampled.error();
  s.dps = std::move(sampled).value();
  s.seconds_sample = seconds_since(t_sample);
  if (simplified) {
    const Clock::time_point t_simplify = Clock::now();
    Result<SimplifyResult> r = simplify(model, s.dps, SimplifyParams{});
    if (!r) return r.error();
    s.dps = select_dps(s.dps, r.value().kept);
    s.seconds_simplify = seconds_since(t_simplify);
  }
  return s;
}

// The bytes of a store file holding the DPs.
Result<std::vector<std::uint8_t>> store_bytes(const Model& model, const SampledModel& dps, Codec codec,
                                              const DpqErrorBounds& bounds = {}) {
  Result<StoreContents> contents = build_store_contents(dps, model.name, codec, bounds);
  if (!contents) return contents.error();
  return serialize_store(contents.value());
}

// One rendered setting: the median frame time and the last frame.
struct Frame {
  double ms = 0;
  Image color;
  NormalImage normals;
};

// One GL context and renderer for the whole run, loaded with one store at a time.
class Bench {
public:
  static Result<std::unique_ptr<Bench>> create(int frames) {
    std::unique_ptr<Bench> b(new Bench);
    b->frames_ = frames;
    Result<std::unique_ptr<HeadlessContext>> context = HeadlessContext::create();
    if (!context) return context.error();
    b->context_ = std::move(context).value();
    Result<std::unique_ptr<Renderer>> renderer = Renderer::create(RendererConfig{});
    if (!renderer) return renderer.error();
    b->renderer_ = std::move(renderer).value();
    return b;
  }

  std::string renderer_string() const { return renderer_->gl_description(); }

  // Replaces the DPs held with a store's, decoded as a reader decodes them, and
  // frames the camera on the store's bounds as dpview does.
  Status load(const std::vector<std::uint8_t>& bytes) {
    Result<StoreView> view = StoreView::parse(bytes, "bench store");
    if (!view) return view.error();
    for (std::uint32_t id : held_) renderer_->remove_chunk(id);
    held_.clear();
    const StoreHeader& h = view.value().header();
    if (Status s = renderer_->set_epsilon(h.epsilon); !s) return s;
    std::vector<DifferentialPoint> dps;
    for (std::size_t i = 0; i < view.value().chunks().size(); ++i) {
      const ChunkInfo& info = view.value().chunks()[i];
      if (Status s = dp::decode_chunk(view.value(), i, dps); !s) return s;
      if (Status s = renderer_->add_chunk(info.chunk_id, info, dps); !s) return s;
      held_.push_back(info.chunk_id);
    }
    if (!camera_for_view(k_view, h.bounds_min, h.bounds_max, double(k_width) / k_height, camera_))
      return make_error(ErrorCode::invalid_argument, std::string("unknown view ") + k_view);
    return {};
  }

  // The exact surface of a model, for Path::reference (tessellated once per
  // model), in the frame its sampled DPs are drawn in: relative to model_origin.
  Status set_reference(const Model& model) {
    if (model.name == reference_model_) return {};
    Result<ReferenceMesh> mesh = tessellate_model(relative_to(model, model_origin(model)), k_reference_grid);
    if (!mesh) return mesh.error();
    if (Status s = renderer_->set_reference(mesh.value()); !s) return s;
    reference_model_ = model.name;
    return {};
  }

  // frames: the frames timed (the reference, which is not timed, draws one).
  Result<Frame> render(Path path, LightMode light, bool moving_light, bool normals, int frames = 0) {
    FrameSettings settings;
    settings.path = path;
    settings.light = light;
    settings.write_normals = normals;
    std::vector<double> ms;
    for (int f = 0; f < (frames > 0 ? frames : frames_); ++f) {
      settings.light_position = frame_light_position(camera_, f, moving_light);
      Result<FrameStats> stats = renderer_->draw(camera_, settings, k_width, k_height);
      if (!stats) return stats.error();
      // Wall time from the start of the draw to glFinish: llvmpipe's GL timer
      // queries read near zero on small frames.
      ms.push_back(stats.value().cpu_ms);
    }
    Frame frame;
    frame.ms = median(std::move(ms));
    frame.color = renderer_->read_color();
    if (normals) {
      Result<NormalImage> n = renderer_->read_normals();
      if (!n) return n.error();
      frame.normals = std::move(n).value();
    }
    return frame;
  }

  Result<Frame> reference() { return render(Path::reference, LightMode::diffuse, false, true, 1); }

private:
  Bench() = default;
  int frames_ = 1;
  std::unique_ptr<HeadlessContext> context_; // declared before the renderer: destroyed after it
  std::unique_ptr<Renderer> renderer_;
  std::vector<std::uint32_t> held_;
  std::string reference_model_;
  Camera camera_;
};

Result<double> psnr(const Frame& test, const Frame& reference) {
  Result<ImageComparison> c = compare_images(test.color, reference.color);
  if (!c) return c.error();
  return c.value().psnr_foreground;
}

Result<double> normal_error(const Frame& test, const Frame& reference) {
  Result<NormalComparison> c = compare_normals(test.normals, reference.normals);
  if (!c) return c.error();
  return c.value().mean_degrees;
}

struct Settings {
  int frames = 5;
  std::vector<std::pair<std::string, int>> models; // name, grid
  int base_grid = 70;
  std::vector<int> splat_grids;
  std::vector<double> epsilons;
  double dpq_epsilon = 0.1;
  std::vector<DpqErrorBounds> dpq_bounds;
};

// Grids give every model about the teapot's 156,800 DPs (full) or about 18,000
// (quick): the teapot has 32 patches, sphere8 8, geomdl_surface01 9.
Settings settings_for(bool quick) {
  Settings s;
  if (quick) {
    s.frames = 3;
    s.models = {{"teapot", 24}, {"sphere8", 48}, {"geomdl_surface01", 45}};
    s.base_grid = 24;
    s.splat_grids = {24, 34, 48};
    s.epsilons = {0.05, 0.2};
  } else {
    s.models = {{"teapot", 70}, {"sphere8", 140}, {"geomdl_surface01", 132}};
    s.splat_grids = {70, 100, 140, 200, 280};
    s.epsilons = {0.02, 0.05, 0.1, 0.2, 0.29};
  }
  s.dpq_epsilon = s.epsilons[s.epsilons.size() / 2];
  // dpbuild's bounds, then 10x and 100x coarser positions with coarser frames
  // (5 degrees is about the largest frame step the format allows).
  s.dpq_bounds = {DpqErrorBounds{}, DpqErrorBounds{1e-4, 1.0}, DpqErrorBounds{1e-3, 4.0}};
  return s;
}

struct Results {
  Table table1, test1, steps, test2, sweep, sweep_dpq;
  std::string renderer;
  std::uint64_t table2_dps = 0;
  double target_psnr = 0, table2_delta = 0;
};

Status table1(Bench& bench, const Settings& set, Results& r) {
  r.table1.header = {"model", "grid", "simplified", "dps", "raw_bytes", "dpq_dps", "dpq_bytes", "seconds_sample",
                     "seconds_simplify", "seconds_pre", "frame_ms_diffuse", "fps_diffuse", "frame_ms_specular",
                     "fps_specular", "dps_per_second_diffuse"};
  for (const auto& [name, grid] : set.models) {
    Result<Model> model = load_model(name);
    if (!model) return model.error();
    for (bool simplified : {false, true}) {
      progress("table 1: " + name + " grid " + std::to_string(grid) + (simplified ? ", simplified" : ", unsimplified"));
      Result<Sampled> s = sample(model.value(), grid, SamplingParams{}.epsilon, 0.0, simplified);
      if (!s) return s.error();
      Result<std::vector<std::uint8_t>> raw = store_bytes(model.value(), s.value().dps, Codec::raw);
      if (!raw) return raw.error();
      Result<std::vector<std::uint8_t>> dpq = store_bytes(model.value(), s.value().dps, Codec::dpq);
      if (!dpq) return dpq.error();
      Result<StoreView> dpq_view = StoreView::parse(dpq.value(), "dpq store");
      if (!dpq_view) return dpq_view.error();
      if (Status st = bench.load(raw.value()); !st) return st;
      Result<Frame> diffuse = bench.render(Path::dp, LightMode::diffuse, true, false);
      if (!diffuse) return diffuse.error();
      Result<Frame> specular = bench.render(Path::dp, LightMode::specular, true, false);
      if (!specular) return specular.error();
      const std::uint64_t dps = s.value().dps.dps.size();
      const double d = diffuse.value().ms, sp = specular.value().ms;
      r.table1.rows.push_back({name, std::to_string(grid), simplified ? "yes" : "no", std::to_string(dps),
                               std::to_string(dps * k_raw_dp_bytes), std::to_string(dpq_view.value().header().dp_count),
                               std::to_string(dpq.value().size()), fixed(s.value().seconds_sample, 4),
                               fixed(s.value().seconds_simplify, 4),
                               fixed(s.value().seconds_sample + s.value().seconds_simplify, 3), fixed(d, 3),
                               fixed(1000.0 / d, 2), fixed(sp, 3), fixed(1000.0 / sp, 2), fixed(double(dps) * 1000.0 / d, 0)});
    }
  }
  return {};
}

// One teapot density of Test 2, unsimplified: its store and its reference (the
// camera frames each store's bounds, so each needs its own).
struct Density {
  std::vector<std::uint8_t> store;
  std::uint64_t dps = 0;
  Frame reference;
};

Status table2(Bench& bench, const Model& teapot, const Settings& set, Results& r) {
  // The unsimplified teapot, so every path draws the same primitives. delta
  // 0.025 at grid 70 is about the smallest that leaves no holes; it scales with
  // the sample spacing.
  r.table2_delta = std::round(0.025 * 70.0 / set.base_grid * 1e4) / 1e4;
  progress("table 2: teapot grid " + std::to_string(set.base_grid) + ", delta " + fixed(r.table2_delta, 4) +
           ", diffuse light");
  Result<Sampled> s = sample(teapot, set.base_grid, SamplingParams{}.epsilon, r.table2_delta, false);
  if (!s) return s.error();
  Result<std::vector<std::uint8_t>> raw = store_bytes(teapot, s.value().dps, Codec::raw);
  if (!raw) return raw.error();
  const std::uint64_t n_dp = s.value().dps.dps.size();
  r.table2_dps = n_dp;
  if (Status st = bench.load(raw.value()); !st) return st;
  Result<Frame> ref = bench.reference();
  if (!ref) return ref.error();

  std::map<Path, double> q1, ms1;
  for (Path p : k_paths) {
    Result<Frame> f = bench.render(p, LightMode::diffuse, false, false);
    if (!f) return f.error();
    Result<double> q = psnr(f.value(), ref.value());
    if (!q) return q.error();
    q1[p] = q.value();
    ms1[p] = f.value().ms;
  }
  r.test1.header = {"path",          "primitives",  "bytes",         "psnr",           "frame_ms",
                    "fps",           "psnr_minus_dp", "fps_over_dp", "bytes_over_dp", "ms_over_ellipse",
                    "primitives_per_second"};
  for (Path p : k_paths) {
    const std::uint64_t per = p == Path::dp || p == Path::dp_analytic ? k_raw_dp_bytes : k_splat_bytes;
    r.test1.rows.push_back({path_name(p), std::to_string(n_dp), std::to_string(n_dp * per), fixed(q1[p], 4),
                            fixed(ms1[p], 3), fixed(1000.0 / ms1[p], 2), fixed(q1[p] - q1[Path::dp], 2),
                            fixed(ms1[Path::dp] / ms1[p], 3), fixed(double(per) / k_raw_dp_bytes, 3),
                            fixed(ms1[p] / ms1[Path::ellipse], 3), fixed(double(n_dp) * 1000.0 / ms1[p], 0)});
  }

  // Test 2: raise the splat density until a path reaches dp's PSNR; count and
  // time are interpolated in log(count) between the two densities that bracket it.
  r.target_psnr = q1[Path::dp];
  r.steps.header = {"path", "grid", "splats", "psnr", "frame_ms"};
  r.test2.header = {"path", "status", "splats", "bytes", "frame_ms", "fps", "splats_over_dp", "bytes_over_dp", "fps_over_dp"};
  std::map<int, Density> densities;
  for (Path p : k_splats) {
    std::string status;
    double count = 0, ms = 0, prev_n = 0, prev_q = 0, prev_ms = 0;
    for (int g : set.splat_grids) {
      auto it = densities.find(g);
      if (it == densities.end()) {
        progress("table 2, test 2: teapot grid " + std::to_string(g));
        Result<Sampled> sg = sample(teapot, g, SamplingParams{}.epsilon, 0.0, false);
        if (!sg) return sg.error();
        Result<std::vector<std::uint8_t>> bytes = store_bytes(teapot, sg.value().dps, Codec::raw);
        if (!bytes) return bytes.error();
        Density d{std::move(bytes).value(), sg.value().dps.dps.size(), {}};
        if (Status st = bench.load(d.store); !st) return st;
        Result<Frame> dref = bench.reference();
        if (!dref) return dref.error();
        d.reference = std::move(dref).value();
        it = densities.emplace(g, std::move(d)).first;
      } else if (Status st = bench.load(it->second.store); !st) {
        return st;
      }
      Result<Frame> f = bench.render(p, LightMode::diffuse, false, false);
      if (!f) return f.error();
      Result<double> q = psnr(f.value(), it->second.reference);
      if (!q) return q.error();
      const double n = double(it->second.dps);
      r.steps.rows.push_back({path_name(p), std::to_string(g), std::to_string(it->second.dps), fixed(q.value(), 4),
                              fixed(f.value().ms, 3)});
      count = n, ms = f.value().ms;
      if (q.value() >= r.target_psnr) {
        if (prev_n == 0) {
          status = "reached_at_same_count";
        } else {
          status = "interpolated";
          const double t = q.value() > prev_q ? (r.target_psnr - prev_q) / (q.value() - prev_q) : 1.0;
          count = std::floor(std::exp(std::log(prev_n) * (1.0 - t) + std::log(n) * t));
          ms = prev_ms + (f.value().ms - prev_ms) * t;
        }
        break;
      }
      prev_n = n, prev_q = q.value(), prev_ms = f.value().ms;
    }
    // Not reached: the densest setting tried is a lower bound on the count.
    if (status.empty()) status = "not_reached_lower_bound";
    const std::uint64_t splats = std::uint64_t(count);
    r.test2.rows.push_back({path_name(p), status, std::to_string(splats), std::to_string(splats * k_splat_bytes),
                            fixed(ms, 2), fixed(1000.0 / ms, 2), fixed(double(splats) / double(n_dp), 3),
                            fixed(double(splats * k_splat_bytes) / double(n_dp * k_raw_dp_bytes), 3),
                            fixed(ms1[Path::dp] / ms, 3)});
  }
  return {};
}

// Every path of the store loaded, diffuse, against the reference: frame ms, PSNR, mean normal angle.
Result<std::vector<std::vector<std::string>>> measure_paths(Bench& bench) {
  Result<Frame> ref = bench.reference();
  if (!ref) return ref.error();
  std::vector<std::vector<std::string>> rows;
  for (Path p : k_paths) {
    Result<Frame> f = bench.render(p, LightMode::diffuse, false, true);
    if (!f) return f.error();
    Result<double> q = psnr(f.value(), ref.value());
    if (!q) return q.error();
    Result<double> angle = normal_error(f.value(), ref.value());
    if (!angle) return angle.error();
    rows.push_back({path_name(p), fixed(f.value().ms, 3), fixed(q.value(), 4), fixed(angle.value(), 4)});
  }
  return rows;
}

Status sweep(Bench& bench, const Model& teapot, const Settings& set, Results& r) {
  r.sweep.header = {"epsilon", "path", "dps", "raw_bytes", "dpq_bytes", "frame_ms", "psnr", "normal_mean_deg"};
  r.sweep_dpq.header = {"epsilon", "position_fraction", "frame_degrees", "path", "dps", "dpq_bytes", "frame_ms", "psnr",
                        "normal_mean_deg"};
  for (double e : set.epsilons) {
    progress("sweep: teapot grid " + std::to_string(set.base_grid) + ", epsilon " + general(e));
    Result<Sampled> s = sample(teapot, set.base_grid, e, 0.0, true);
    if (!s) return s.error();
    const std::uint64_t dps = s.value().dps.dps.size();
    Result<std::vector<std::uint8_t>> raw = store_bytes(teapot, s.value().dps, Codec::raw);
    if (!raw) return raw.error();
    Result<std::vector<std::uint8_t>> dpq = store_bytes(teapot, s.value().dps, Codec::dpq);
    if (!dpq) return dpq.error();
    // Rendered from the lossless store: this sweep is epsilon's error alone.
    if (Status st = bench.load(raw.value()); !st) return st;
    Result<std::vector<std::vector<std::string>>> rows = measure_paths(bench);
    if (!rows) return rows.error();
    for (const auto& m : rows.value())
      r.sweep.rows.push_back({general(e), m[0], std::to_string(dps), std::to_string(dps * k_raw_dp_bytes),
                              std::to_string(dpq.value().size()), m[1], m[2], m[3]});
    if (e != set.dpq_epsilon) continue;
    // The codec's quantization on top: the same DPs in dpq stores of coarser bounds, rendered as decoded.
    for (const DpqErrorBounds& b : set.dpq_bounds) {
      progress("sweep: dpq position " + general(b.position_fraction) + " of the diagonal, frame " +
               general(b.frame_degrees) + " degrees");
      Result<std::vector<std::uint8_t>> q = store_bytes(teapot, s.value().dps, Codec::dpq, b);
      if (!q) return q.error();
      if (Status st = bench.load(q.value()); !st) return st;
      Result<std::vector<std::vector<std::string>>> qrows = measure_paths(bench);
      if (!qrows) return qrows.error();
      for (const auto& m : qrows.value())
        r.sweep_dpq.rows.push_back({general(e), general(b.position_fraction), general(b.frame_degrees), m[0],
                                    std::to_string(dps), std::to_string(q.value().size()), m[1], m[2], m[3]});
    }
  }
  return {};
}

// gnuplot script with the data inline (one block per path, so each curve is
// one unbroken line), written beside the plots so they can be redrawn.
Status plot(const fs::path& out, const Settings& set, const Results& r) {
  const auto quoted = [](std::string s) {
    std::erase(s, '\'');
    return "'" + s + "'";
  };
  std::string gp;
  // Blocks: $sweepK and $dpqK hold path K's rows of sweep.csv and sweep_dpq.csv.
  const auto blocks = [&gp](const Table& t, const std::string& prefix, std::size_t path_column) {
    for (std::size_t k = 0; k < std::size(k_paths); ++k) {
      gp += "$" + prefix + std::to_string(k) + " << EOD\n";
      for (const auto& row : t.rows)
        if (row[path_column] == path_name(k_paths[k])) gp += csv_line(row);
      gp += "EOD\n";
    }
  };
  blocks(r.sweep, "sweep", 1);
  blocks(r.sweep_dpq, "dpq", 3);
  gp += "set terminal pngcairo size 1100,450\nset datafile separator ','\nset grid\nset key outside right\n"
        "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n";
  const std::string where = r.renderer + ", 800x600";
  // One figure: PSNR (left) and mean normal angle (right) against x, one curve per path.
  const auto figure = [&](const std::string& file, const std::string& title, const std::string& prefix,
                          const std::string& x, int psnr_col, const std::string& xlabel) {
    gp += "set output " + quoted((out / file).string()) + "\n";
    gp += "set multiplot layout 1,2 title " + quoted(title + "; " + where) + "\n";
    for (auto [col, ylabel] : {std::pair{psnr_col, "PSNR vs reference (dB)"},
                               std::pair{psnr_col + 1, "mean normal angle vs reference (deg)"}}) {
      gp += "set xlabel " + quoted(xlabel) + "; set ylabel " + quoted(ylabel) + "\nplot ";
      for (std::size_t k = 0; k < std::size(k_paths); ++k)
        gp += std::string(k ? ", " : "") + "$" + prefix + std::to_string(k) + " using " + x + ":" +
              std::to_string(col) + " with linespoints title " + quoted(path_name(k_paths[k]));
      gp += "\n";
    }
    gp += "unset multiplot\n";
  };
  const std::string teapot = "teapot grid " + std::to_string(set.base_grid);
  const std::string eps = "epsilon " + joined(set.epsilons, general);
  figure("sweep_time.png", teapot + ", " + eps, "sweep", "6", 7, "ms per frame (draw to glFinish)");
  figure("sweep_bytes.png", teapot + ", " + eps, "sweep", "($5/1000)", 7, "store kB (dpq)");
  figure("sweep_dpq.png", teapot + ", epsilon " + general(set.dpq_epsilon) + ", dpq error bounds", "dpq", "($6/1000)", 8,
         "store kB (dpq, coarser bounds to the left)");
  const fs::path script = out / "sweep.gp";
  if (Status s = write_text(script, gp); !s) return s;
  const fs::path log = out / "gnuplot.log";
  const std::string command = "gnuplot " + quoted(script.string()) + " 2>" + quoted(log.string());
  const int rc = std::system(command.c_str());
  std::ifstream err(log);
  const std::string message((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  fs::remove(log);
  if (rc != 0) return make_error(ErrorCode::io, "gnuplot " + script.string() + " failed (is it installed? scripts/setup): " + message);
  return {};
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

} // namespace

Status run_paper(const PaperOptions& options) {
  const Clock::time_point start = Clock::now();
  Settings set = settings_for(options.quick);
  if (options.frames > 0) set.frames = options.frames;
  const fs::path out = options.out.empty() ? fs::path(options.quick ? "bench/results/quick" : "bench/results") : fs::path(options.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return make_error(ErrorCode::io, out.string() + ": " + ec.message());

  Result<std::unique_ptr<Bench>> bench = Bench::create(set.frames);
  if (!bench) return bench.error();
  Results r;
  r.renderer = bench.value()->renderer_string();
  progress("renderer " + r.renderer + ", " + std::to_string(set.frames) + " frames per setting, output " + out.string());
  Result<Model> teapot = load_model("teapot");
  if (!teapot) return teapot.error();
  if (Status s = bench.value()->set_reference(teapot.value()); !s) return s;
  if (Status s = table1(*bench.value(), set, r); !s) return s;
  if (Status s = table2(*bench.value(), teapot.value(), set, r); !s) return s;
  if (Status s = sweep(*bench.value(), teapot.value(), set, r); !s) return s;

  for (auto [table, file] : {std::pair{&r.table1, "table1.csv"}, std::pair{&r.test1, "table2_test1.csv"},
                             std::pair{&r.steps, "table2_steps.csv"}, std::pair{&r.test2, "table2_test2.csv"},
                             std::pair{&r.sweep, "sweep.csv"}, std::pair{&r.sweep_dpq, "sweep_dpq.csv"}})
    if (Status s = write_text(out / file, table->csv()); !s) return s;
  if (Status s = plot(out, set, r); !s) return s;

  const double wall = seconds_since(start);
  const unsigned cpus = std::thread::hardware_concurrency();
  // Timings are only comparable at a similar load: the machine may be shared.
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) != 3) load[0] = load[1] = load[2] = 0;
  const nlohmann::json run = {
      {"command", options.command_line},
      {"renderer", r.renderer},
      {"size", std::to_string(k_width) + "x" + std::to_string(k_height)},
      {"frames", set.frames},
      {"wall_seconds", std::round(wall * 10.0) / 10.0},
      {"date", utc_now()},
      {"cpus", cpus},
      {"load_average_1_5_15", {load[0], load[1], load[2]}},
      {"models", joined(set.models, [](const auto& m) { return m.first + ":" + std::to_string(m.second); })},
      {"table2_grid", set.base_grid},
      {"splat_grids", joined(set.splat_grids, [](int g) { return std::to_string(g); })},
      {"epsilons", joined(set.epsilons, general)},
      {"dpq_epsilon", set.dpq_epsilon},
      {"dpq_bounds", joined(set.dpq_bounds, [](const DpqErrorBounds& b) {
         return general(b.position_fraction) + "/" + general(b.frame_degrees);
       })},
  };
  if (Status s = write_text(out / "run.json", run.dump(1) + "\n"); !s) return s;

  std::string md = "# Benchmark results\n\n`" + options.command_line + "`: " + fixed(wall, 1) + " s wall, renderer `" +
                   r.renderer + "`, 800 x 600, median of " + std::to_string(set.frames) +
                   " frames (wall time from draw to glFinish), " + std::to_string(cpus) + " CPUs, load average " +
                   fixed(load[1], 1) + " over the last 5 minutes at the end.\n\n";
  md += "## Table 1 (dp path, moving light)\n\n" + r.table1.markdown() + "\n";
  md += "## Table 2, Test 1 (teapot grid " + std::to_string(set.base_grid) + ", delta " + fixed(r.table2_delta, 4) +
        ", " + std::to_string(r.table2_dps) + " primitives, diffuse)\n\n" + r.test1.markdown() + "\n";
  md += "## Table 2, Test 2 (splats to reach dp's " + fixed(r.target_psnr, 2) + " dB)\n\n" + r.test2.markdown() +
        "\nDensities tried:\n\n" + r.steps.markdown() + "\n";
  md += "## Epsilon sweep (teapot grid " + std::to_string(set.base_grid) +
        ", diffuse; raw stores; normals written in every frame)\n\n" + r.sweep.markdown() + "\n";
  md += "![PSNR against time](sweep_time.png) ![PSNR against bytes](sweep_bytes.png)\n\n";
  md += "## dpq quantization (epsilon " + general(set.dpq_epsilon) +
        ", rendered from the dpq stores; position bound as a fraction of the diagonal)\n\n" + r.sweep_dpq.markdown() +
        "\n![PSNR against dpq bytes](sweep_dpq.png)\n";
  if (Status s = write_text(out / "summary.md", md); !s) return s;
  progress("wrote " + out.string() + " (" + fixed(wall, 1) + " s)");
  return {};
}

} // namespace dp::bench
