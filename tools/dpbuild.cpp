// dpbuild: sample a model into differential points and write a .dps store.
#include "dpbuild_points.hpp"
#include "progress_bar.hpp"

#include <dp/codec.hpp>
#include <dp/mesh_io.hpp>
#include <dp/model_builder.hpp>
#include <dp/model_check.hpp>
#include <dp/model_io.hpp>
#include <dp/warp.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int fail(const dp::Error& e) {
  std::fprintf(stderr, "dpbuild: error: %s\n", e.describe().c_str());
  return 1;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"Sample a Bezier / NURBS model into differential points and write a .dps store.\n"
               "MODEL is a built-in name (teapot, sphere8, geomdl_surface01) or a .bpt / .obj file;\n"
               "a .ply / .obj (v/f) / .off / .stl mesh or .ply / .xyz / .las point cloud gives DPs at its points with estimated\n"
               "curvature, simplified against the input's own points and edges (--check counts the ones left uncovered)."};
  std::string model_arg, out_path, codec_arg = "dpq", orient_arg = "outward";
  dp::SamplingParams params;
  bool json = false, quiet = false, no_simplify = false;
  dp::SimplifyParams simplify_params;
  app.add_option("MODEL", model_arg, "built-in model name or model file")->required();
  app.add_option("-o,--output", out_path, "output store (.dps)")->required();
  app.add_option("--grid", params.grid, "samples per patch along u and v (N x N per patch)")
      ->capture_default_str()->check(CLI::Range(1, 20000));
  app.add_option("--epsilon", params.epsilon, "max principal error, in (0, 1]")->capture_default_str();
  app.add_option("--delta", params.delta,
                 "max principal half-width in model units (default: 3 x the median distance between "
                 "grid-adjacent samples, so unsimplified rectangles overlap at any grid and scale)");
  app.add_option("--codec", codec_arg, "chunk codec: dpq (compact), dpq-fast (dpq's quantization, faster to decode, up to 1.25 x the bytes), "
                 "raw (62 B/DP), draco, meshopt (baselines)")
      ->capture_default_str();
  std::uint64_t warp_seed = 0;
  auto* warp = app.add_option("--warp", warp_seed, "rotate and smoothly warp the model first (seed), see dp/warp.hpp");
  app.add_option("--orient", orient_arg, "normal orientation: outward (positive volume), keep (pu x pv), flip")
      ->capture_default_str()->check(CLI::IsMember({"outward", "keep", "flip"}));
  app.add_flag("--no-simplify", no_simplify, "keep every sample (default: simplify); implies --levels 1");
  app.add_flag("--clip-edges", params.clip_edges,
               "clip rectangles at open boundaries and creases over 30 degrees (store format 1.4; docs/dp-method.md section 14)");
  // The hierarchy is the default: dpserve sends and dpview draws the cut a
  // view needs, coarse to fine, so a viewer pays for the coarse levels only
  // where they are its first whole picture (docs/streaming.md).
  int levels = 0;
  dp::HierarchyParams hierarchy;
  app.add_option("--levels", levels,
                 "levels of detail: 0 (default) picks them: each coarser level at 4 x epsilon, 2.5 x delta and the grid / 2.5, "
                 "down to a grid of 4, less a coarsest level holding over 1 / 2.5 of the next one's DPs; "
                 "(meshes and clouds: k-d tree nodes, coarser levels until one node holds a level); "
                 "1 writes one level, one chunk per patch (format 1.2's layout)")
      ->capture_default_str()->check(CLI::Range(0, int(dp::k_store_max_levels)));
  app.add_option("--node-dps", hierarchy.target_node_dps,
                 "levels of detail: split a node while it would hold more DPs than this (nodes above 2 x are rebuilt)")
      ->capture_default_str()->check(CLI::Range(64, 1 << 20));
  app.add_option("--level-epsilon-factor", hierarchy.epsilon_factor,
                 "levels of detail: epsilon grows by this from a level to the next coarser one (capped at 1)")
      ->capture_default_str()->check(CLI::Range(1.0, 16.0));
  app.add_option("--level-delta-factor", hierarchy.delta_factor,
                 "levels of detail: delta grows, and the sampling grid shrinks, by this from a level to the next coarser one")
      ->capture_default_str()->check(CLI::Range(1.25, 8.0));
  double shading_degrees = 0.0;
  app.add_option("--level-shading-degrees", shading_degrees,
                 "levels of detail: refine a node also while its DPs, whose shading normals stray more than this many "
                 "degrees (RMS) from the surface's, are over the pixel threshold wide (0: the geometric deviation alone)")
      ->capture_default_str()->check(CLI::Range(0.0, 90.0));
  app.add_flag("!--within-patches", simplify_params.across_patches,
               "simplify each patch on its own (default: DPs may cover neighbouring patches)");
  app.add_option("--witness-density", simplify_params.witness_density,
                 "simplification: true-surface witnesses per sampling cell along u and v")
      ->capture_default_str()->check(CLI::Range(1, 16));
  app.add_option("--max-neighbours", simplify_params.max_neighbours,
                 "simplification: neighbours a DP may inherit (more: fewer DPs, slower)")
      ->capture_default_str()->check(CLI::Range(8, 256));
  bool check = false;
  int holes_grid = 0;
  app.add_flag("--check", check,
               "after writing, decode the store and report the worst curvature error against finite differences, "
               "the worst frame orthonormality error and the holes fraction; exit 3 on NaN/Inf or holes");
  app.add_option("--check-holes-grid", holes_grid, "holes check samples per patch along u and v (default 4 x --grid)")
      ->check(CLI::Range(1, 20000));
  dp::EstimatorParams estimator;
  app.add_option("--radius", estimator.radius, "meshes and clouds: curvature fit radius, model units (default: chosen from the data)");
  app.add_option("--radius-spacings", estimator.radius_spacings, "meshes and clouds: fit radius in sample spacings (default: chosen)");
  app.add_option("--jet-degree", estimator.degree, "meshes and clouds: degree of the fitted polynomial")
      ->capture_default_str()->check(CLI::IsMember({2, 3}));
  app.add_option("--threads", estimator.threads, "meshes and clouds: estimator threads (0: DP_THREADS, else all cores)")
      ->capture_default_str()->check(CLI::Range(0, 256));
  app.add_flag("--json", json, "print one JSON summary object on stdout");
  app.add_flag("-q,--quiet", quiet, "no progress output on stderr (a bar on a terminal, plain lines otherwise)");
  CLI11_PARSE(app, argc, argv);

  params.orientation = orient_arg == "keep"   ? dp::Orientation::keep
                       : orient_arg == "flip" ? dp::Orientation::flip
                                              : dp::Orientation::outward;
  dp::Result<dp::Codec> codec = dp::parse_codec(codec_arg);
  if (!codec) return fail(codec.error());

  if (dp::is_point_set_input(model_arg)) {
    dp::tools::PointBuildArgs pa;
    pa.input = model_arg;
    pa.output = out_path;
    pa.codec = codec.value();
    pa.estimator = estimator;
    pa.sampling.epsilon = params.epsilon;
    pa.sampling.delta = params.delta;
    pa.simplify = !no_simplify;
    pa.hierarchy = levels != 1 && !no_simplify;
    pa.hierarchy_params = hierarchy;
    pa.hierarchy_params.levels = levels;
    pa.hierarchy_params.max_node_dps = 2 * hierarchy.target_node_dps;
    pa.check = check;
    pa.json = json;
    pa.quiet = quiet;
    return dp::tools::build_point_set_store(pa);
  }
  const auto t0 = std::chrono::steady_clock::now();
  dp::Result<dp::Model> model = dp::load_model(model_arg);
  if (!model) return fail(model.error());
  if (warp->count() > 0) model = dp::warp_model(model.value(), warp_seed);
  if (!quiet) std::fprintf(stderr, "dpbuild: %s: %zu patches, sampling %d x %d per patch\n",
                           model.value().name.c_str(), model.value().patches.size(), params.grid, params.grid);

  dp::BuildOptions options;
  options.sampling = params;
  options.simplify = !no_simplify;
  options.simplify_params = simplify_params;
  options.codec = codec.value();
  options.hierarchy = levels != 1 && !no_simplify;
  hierarchy.levels = levels;
  hierarchy.max_node_dps = 2 * hierarchy.target_node_dps;
  hierarchy.normal_error_reference = shading_degrees * M_PI / 180.0;
  options.hierarchy_params = hierarchy;
  dp::tools::ProgressBar bar("dpbuild", !quiet, dp::tools::ProgressBar::stderr_is_terminal());
  dp::Result<dp::BuiltStore> built = dp::build_store(model.value(), options, [&bar](dp::BuildStage stage, double f) {
    bar.update(dp::build_stage_name(stage), f);
  });
  if (!built) return fail(built.error());
  const dp::BuiltStore& b = built.value();
  const dp::SampledModel& s = b.stored;
  const std::size_t sampled_dps = b.sampled_dps;
  const double seconds_sample = b.seconds_sample, seconds_simplify = b.seconds_simplify;
  const std::uint64_t uncovered_witnesses = b.uncovered_witnesses;
  const dp::StoreContents& contents = b.contents;
  if (!quiet && !b.level_dps.empty()) {
    std::fprintf(stderr, "dpbuild: %zu levels built node by node in %.3f s%s; DPs per level, coarse to fine:",
                 b.level_dps.size(), seconds_simplify, s.flipped ? ", normals flipped outward" : "");
    for (std::uint64_t n : b.level_dps) std::fprintf(stderr, " %llu", (unsigned long long)n);
    std::fprintf(stderr, " (finest: %zu sampled); shading error per level, RMS degrees:", sampled_dps);
    for (double d : b.level_normal_error_degrees) std::fprintf(stderr, " %.3g", d);
    std::fprintf(stderr, "\n");
  } else if (!quiet) {
    std::fprintf(stderr, "dpbuild: %zu DPs sampled in %.3f s (%.2f M DPs/s)%s\n", sampled_dps, seconds_sample,
                 double(sampled_dps) / seconds_sample * 1e-6, s.flipped ? ", normals flipped outward" : "");
    if (!no_simplify)
      std::fprintf(stderr, "dpbuild: simplified to %zu DPs (%.2fx fewer) in %.3f s\n", s.dps.size(),
                   double(sampled_dps) / double(std::max<std::size_t>(s.dps.size(), 1)), seconds_simplify);
  }

  const auto t_write = std::chrono::steady_clock::now();
  dp::Result<std::vector<std::uint8_t>> bytes = dp::serialize_store(contents);
  if (!bytes) return fail(bytes.error());
  if (dp::Status st = dp::write_file_atomic(out_path, bytes.value()); !st) return fail(st.error());
  const double seconds_write = b.seconds_encode + seconds_since(t_write);
  const double seconds = seconds_since(t0);
  if (!quiet) std::fprintf(stderr, "dpbuild: wrote %s (%zu bytes, %zu chunks) in %.3f s\n", out_path.c_str(),
                           bytes.value().size(), contents.chunks.size(), seconds);

  nlohmann::json check_json;
  int exit_status = 0;
  if (check) {
    // Check what a reader gets: the written bytes, decoded.
    dp::Result<dp::StoreView> view = dp::StoreView::parse(bytes.value(), out_path);
    if (!view) return fail(view.error());
    std::vector<dp::DifferentialPoint> decoded, chunk;
    // The finest level (the whole store when it has one level).
    const dp::LevelRange finest = dp::level_range(view.value().chunks(), view.value().header().level_count - 1);
    for (std::size_t i = finest.first; i < finest.end; ++i) {
      if (dp::Status st = dp::decode_chunk(view.value(), i, chunk); !st) return fail(st.error());
      decoded.insert(decoded.end(), chunk.begin(), chunk.end());
    }
    dp::Result<dp::ModelCheck> c = dp::check_model(dp::relative_to(model.value(), s.origin), decoded, s.flipped, s.epsilon,
                                                   std::min(params.grid, 32), holes_grid > 0 ? holes_grid : 4 * params.grid);
    if (!c) return fail(c.error());
    const dp::ModelCheck& r = c.value();
    std::fprintf(stderr,
                 "dpbuild: check: worst curvature error %.3g (vs finite differences, %llu points, %llu singular "
                 "skipped), worst frame orthonormality error %.3g, %llu non-finite DPs, holes fraction %.3g "
                 "(%llu of %llu)\n",
                 r.worst_curvature_error, (unsigned long long)r.curvature_points,
                 (unsigned long long)r.curvature_skipped, r.worst_orthonormality,
                 (unsigned long long)r.nonfinite_dps, r.holes.fraction(), (unsigned long long)r.holes.uncovered,
                 (unsigned long long)r.holes.samples);
    check_json = {{"worst_curvature_error", r.worst_curvature_error},
                  {"curvature_points", r.curvature_points},
                  {"curvature_skipped", r.curvature_skipped},
                  {"worst_orthonormality_error", r.worst_orthonormality},
                  {"nonfinite_dps", r.nonfinite_dps},
                  {"holes_fraction", r.holes.fraction()}};
    if (r.nonfinite_dps > 0 || r.holes.uncovered > 0) exit_status = 3;
  }

  if (json) {
    nlohmann::json j = {
        {"model", model.value().name},
        {"output", out_path},
        {"codec", dp::codec_name(codec.value())},
        {"grid", params.grid},
        {"epsilon", s.epsilon},
        {"delta", s.delta},
        {"flipped", s.flipped},
        {"origin", {s.origin.x, s.origin.y, s.origin.z}},
        {"dps", s.dps.size()},
        {"sampled_dps", sampled_dps},
        {"simplified", !no_simplify},
        {"seconds_simplify", seconds_simplify},
        {"uncovered_witnesses", uncovered_witnesses},
        {"patches", model.value().patches.size()},
        {"chunks", contents.chunks.size()},
        {"bytes", bytes.value().size()},
        {"raw_bytes", s.dps.size() * dp::k_raw_dp_bytes},
        {"seconds", seconds},
        {"seconds_sample", seconds_sample},
        {"seconds_write", seconds_write},
        {"seconds_encode", b.seconds_encode},
        {"dps_per_second_sample", seconds_sample > 0 ? double(sampled_dps) / seconds_sample : 0.0},
        {"levels", b.level_dps.empty() ? nlohmann::json::array({s.dps.size()}) : nlohmann::json(b.level_dps)},
        {"level_normal_error_degrees", nlohmann::json(b.level_normal_error_degrees)},
    };
    if (check) j["check"] = check_json;
    std::cout << j.dump() << "\n";
  }
  return exit_status;
}
