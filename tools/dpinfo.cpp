// dpinfo: figures of an existing .dps store, optionally with a full checksum
// pass, its holes against the true surface (--holes), or its errors against
// another store of the same DPs (--compare).
#include <dp/codec.hpp>
#include <dp/compare.hpp>
#include <dp/coverage.hpp>
#include <dp/lod_select.hpp>
#include <dp/model_io.hpp>
#include <dp/parallel.hpp>
#include <dp/sampling.hpp>
#include <dp/store.hpp>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <iostream>

namespace {

// One level of the hierarchy (the whole store for a single-level one): its
// node count, DPs, payload bytes, largest node and 95th percentile node size,
// largest geometric error and its epsilon and delta.
nlohmann::json level_figures(const dp::StoreView& view, std::uint32_t level) {
  const dp::LevelRange r = dp::level_range(view.chunks(), level);
  std::uint64_t dps = 0, bytes = 0;
  float error = 0;
  std::vector<std::uint32_t> sizes;
  for (std::uint32_t i = r.first; i < r.end; ++i) {
    const dp::ChunkInfo& c = view.chunks()[i];
    dps += c.dp_count;
    bytes += c.payload_bytes;
    error = std::max(error, c.geometric_error);
    sizes.push_back(c.dp_count);
  }
  std::sort(sizes.begin(), sizes.end());
  const auto at = [&](double q) { return sizes.empty() ? 0u : sizes[std::size_t(q * double(sizes.size() - 1) + 0.5)]; };
  const dp::ChunkInfo* first = r.end > r.first ? &view.chunks()[r.first] : nullptr;
  return {{"level", level},          {"nodes", r.end - r.first},
          {"dps", dps},              {"bytes", bytes},
          {"node_dps_max", at(1.0)}, {"node_dps_p95", at(0.95)},
          {"geometric_error", error}, {"epsilon", first ? first->epsilon : view.header().epsilon},
          {"delta", first ? first->delta : view.header().delta}};
}

struct SelectArgs {
  std::string view;          // a canonical view name; empty: no selection
  double distance = 1.0;     // times the view's framing distance
  double height_pixels = 0;  // > 0: the distance at which the model's bounding sphere is this tall
  int width = 800, height = 600;
  dp::SelectionParams params;
};

// The cut lod_select.hpp chooses for a canonical view of the store: what it
// draws and what reaching it fetches, against the whole store.
nlohmann::json selection_figures(const dp::StoreView& view, std::uint64_t file_bytes, const SelectArgs& a) {
  const dp::StoreHeader& h = view.header();
  dp::Camera camera;
  if (!dp::camera_for_view(a.view, h.bounds_min, h.bounds_max, double(a.width) / a.height, camera))
    return {{"error", "unknown view '" + a.view + "'"}};
  const glm::dvec3 dir = glm::normalize(camera.eye - camera.target);
  double d = a.distance * glm::length(camera.eye - camera.target);
  if (a.height_pixels > 0) {
    const double radius = 0.5 * glm::length(h.bounds_max - h.bounds_min);
    d = radius / std::sin(0.5 * glm::radians(camera.fov_y_degrees) * a.height_pixels / a.height);
  }
  camera.eye = camera.target + d * dir;
  dp::fit_depth_range(camera, h.bounds_min, h.bounds_max);
  const dp::Selection s = dp::select_nodes(view.chunks(), camera, a.height, a.params);
  std::uint64_t fetch_bytes = 0;
  std::vector<std::uint64_t> per_level(h.level_count, 0);
  for (std::uint32_t i : s.fetch) fetch_bytes += view.chunks()[i].payload_bytes;
  for (std::uint32_t i : s.cut) per_level[view.chunks()[i].level] += view.chunks()[i].dp_count;
  // The camera in world coordinates (the store's positions are relative to
  // its origin), for dpview --eye --target --up to draw this very view.
  const glm::dvec3 eye = camera.eye + h.origin, target = camera.target + h.origin;
  return {{"view", a.view},
          {"viewport", {a.width, a.height}},
          {"eye_distance", d},
          {"eye", {eye.x, eye.y, eye.z}},
          {"target", {target.x, target.y, target.z}},
          {"up", {camera.up.x, camera.up.y, camera.up.z}},
          {"fov_y_degrees", camera.fov_y_degrees},
          {"sse_pixels", a.params.sse_pixels},
          {"cut_nodes", s.cut.size()},
          {"cut_dps", s.dps},
          {"cut_bytes", s.bytes},
          {"cut_dps_per_level", per_level},
          {"fetch_nodes", s.fetch.size()},
          {"fetch_bytes", fetch_bytes},
          {"fetch_fraction_of_store", double(fetch_bytes) / double(std::max<std::uint64_t>(file_bytes, 1))},
          {"worst_error_pixels", s.worst_error_pixels},
          {"budget_limited", s.budget_limited}};
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"Print the figures of a .dps store; --verify checks every chunk checksum;\n"
               "--compare OTHER.dps reports OTHER's errors against FILE (the reference), chunk by chunk."};
  std::string path, other_path;
  bool json = false, verify = false;
  std::string holes_model, orient_arg = "outward";
  int holes_grid = 280;
  app.add_option("FILE", path, "store file (.dps)")->required();
  app.add_flag("--json", json, "print one JSON object on stdout");
  app.add_flag("--verify", verify, "verify every chunk checksum (non-zero exit on any failure)");
  app.add_option("--holes", holes_model,
                 "MODEL the store was built from: sample its true surface and report the fraction no DP covers");
  app.add_option("--holes-grid", holes_grid, "holes check samples per patch along u and v (4 x the default build grid)")
      ->capture_default_str()->check(CLI::Range(1, 20000));
  app.add_option("--orient", orient_arg, "orientation the store was built with (as dpbuild --orient)")
      ->capture_default_str()->check(CLI::IsMember({"outward", "keep", "flip"}));
  app.add_option("--compare", other_path, "a store of the same DPs (another codec) to measure against FILE");
  SelectArgs select;
  app.add_option("--select", select.view,
                 "VIEW (front, three-quarter, ...): the levels-of-detail cut for that view: its DPs and bytes, and the "
                 "bytes fetched to reach it");
  app.add_option("--select-distance", select.distance, "--select: the eye at this many times the view's distance")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--select-height-px", select.height_pixels,
                 "--select: the eye where the model's bounding sphere is this many pixels tall (overrides the distance)")
      ->check(CLI::PositiveNumber);
  app.add_option("--select-width", select.width, "--select: viewport width")->capture_default_str()->check(CLI::Range(1, 65536));
  app.add_option("--select-height", select.height, "--select: viewport height")->capture_default_str()->check(CLI::Range(1, 65536));
  app.add_option("--sse", select.params.sse_pixels, "--select: screen-space error threshold, pixels")
      ->capture_default_str()->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  dp::Result<dp::Store> store = dp::Store::open(path);
  if (!store) {
    std::fprintf(stderr, "dpinfo: error: %s\n", store.error().describe().c_str());
    return 1;
  }
  const dp::StoreView& view = store.value().view();
  const dp::StoreHeader& h = view.header();

  // Decoding every chunk both verifies its checksum and counts non-finite DPs.
  std::uint64_t nonfinite = 0;
  std::size_t bad_chunks = 0;
  // Chunks decode on every core, each into its own slot; errors and DPs are
  // then taken in chunk order, so the output is the one-thread output.
  const std::size_t chunk_count = view.chunks().size();
  std::vector<std::vector<dp::DifferentialPoint>> chunks(chunk_count);
  std::vector<dp::Status> decoded(chunk_count);
  dp::parallel_for(chunk_count, dp::default_thread_count(),
                   [&](std::size_t i) { decoded[i] = dp::decode_chunk(view, i, chunks[i]); });
  // Every level's DPs (for the holes check, level by level).
  std::vector<std::vector<dp::DifferentialPoint>> level_dps(h.level_count);
  for (std::size_t i = 0; i < chunk_count; ++i) {
    if (!decoded[i]) {
      ++bad_chunks;
      std::fprintf(stderr, "dpinfo: error: %s\n", decoded[i].error().describe().c_str());
      continue;
    }
    for (const dp::DifferentialPoint& dp : chunks[i]) nonfinite += dp::is_finite(dp) ? 0 : 1;
    if (!holes_model.empty())
      level_dps[view.chunks()[i].level].insert(level_dps[view.chunks()[i].level].end(), chunks[i].begin(), chunks[i].end());
    std::vector<dp::DifferentialPoint>().swap(chunks[i]); // a copy at most one chunk at a time
  }

  // holes: of the finest level (the whole store for one level); level_holes: of each.
  std::optional<dp::HolesReport> holes;
  std::vector<dp::HolesReport> level_holes;
  if (!holes_model.empty()) {
    dp::Result<dp::Model> model = dp::load_model(holes_model);
    if (!model) {
      std::fprintf(stderr, "dpinfo: error: %s\n", model.error().describe().c_str());
      return 1;
    }
    // The orientation the DPs were built with decides which side a normal is on.
    bool flip = orient_arg == "flip";
    if (orient_arg == "outward") {
      dp::SamplingParams probe;
      probe.grid = 16;
      dp::Result<dp::SampledModel> sampled = dp::sample_model(model.value(), probe);
      if (!sampled) {
        std::fprintf(stderr, "dpinfo: error: %s\n", sampled.error().describe().c_str());
        return 1;
      }
      flip = sampled.value().flipped;
    }
    const dp::Model relative = dp::relative_to(model.value(), h.origin);
    for (std::uint32_t l = 0; l < h.level_count; ++l) {
      const dp::LevelRange lr = dp::level_range(view.chunks(), l);
      const double epsilon = lr.end > lr.first ? view.chunks()[lr.first].epsilon : h.epsilon;
      dp::Result<dp::HolesReport> r = dp::count_holes(
          relative, holes_grid, flip, level_dps[l],
          dp::default_coverage_tolerance(dp::control_bounds(model.value()).diagonal(), epsilon));
      if (!r) {
        std::fprintf(stderr, "dpinfo: error: %s\n", r.error().describe().c_str());
        return 1;
      }
      level_holes.push_back(r.value());
      std::vector<dp::DifferentialPoint>().swap(level_dps[l]);
    }
    holes = level_holes.back();
  }

  if (!other_path.empty()) {
    dp::Result<dp::Store> other = dp::Store::open(other_path);
    if (!other) {
      std::fprintf(stderr, "dpinfo: error: %s\n", other.error().describe().c_str());
      return 1;
    }
    const dp::StoreView& ov = other.value().view();
    if (ov.chunks().size() != view.chunks().size() || ov.header().dp_count != h.dp_count) {
      std::fprintf(stderr, "dpinfo: error: %s and %s do not hold the same chunks (%zu / %zu chunks, %llu / %llu DPs)\n",
                   path.c_str(), other_path.c_str(), view.chunks().size(), ov.chunks().size(),
                   (unsigned long long)h.dp_count, (unsigned long long)ov.header().dp_count);
      return 1;
    }
    const double diagonal = glm::length(h.bounds_max - h.bounds_min);
    const double floor = dp::DpqErrorBounds{}.curvature_floor_fraction / diagonal;
    dp::CompareStats stats;
    std::vector<dp::DifferentialPoint> ref, oth;
    for (std::size_t i = 0; i < view.chunks().size(); ++i) {
      for (auto [v, out] : {std::pair{&view, &ref}, std::pair{&ov, &oth}}) {
        if (dp::Status s = dp::decode_chunk(*v, i, *out); !s) {
          std::fprintf(stderr, "dpinfo: error: %s\n", s.error().describe().c_str());
          return 2;
        }
      }
      // Positions are relative to each store's origin: compare them in FILE's frame.
      if (const glm::dvec3 shift = ov.header().origin - h.origin; shift != glm::dvec3(0.0))
        for (dp::DifferentialPoint& d : oth) d.position = glm::vec3(glm::dvec3(d.position) + shift);
      dp::compare_dps(ref, oth, floor, stats);
    }
    const double max_pos = stats.max_position_error / diagonal, mean_pos = stats.mean_position_error() / diagonal;
    if (json) {
      nlohmann::json j = {
          {"reference", path},
          {"other", other_path},
          {"reference_codec", dp::codec_name(h.codec)},
          {"other_codec", dp::codec_name(ov.header().codec)},
          {"dps", h.dp_count},
          {"unmatched", stats.unmatched},
          {"max_position_error", max_pos},
          {"mean_position_error", mean_pos},
          {"max_frame_degrees", stats.max_frame_degrees},
          {"max_curvature_relative", stats.max_curvature_relative},
          {"curvature_floor", floor},
          {"colour_mismatches", stats.colour_mismatches},
          {"reference_bytes_per_dp", double(store.value().file_bytes()) / double(std::max<std::uint64_t>(h.dp_count, 1))},
          {"other_bytes_per_dp", double(other.value().file_bytes()) / double(std::max<std::uint64_t>(h.dp_count, 1))},
      };
      std::cout << j.dump() << "\n";
    } else {
      std::printf("%s (%s) against %s (%s), %llu DPs, %llu unmatched\n", other_path.c_str(),
                  dp::codec_name(ov.header().codec), path.c_str(), dp::codec_name(h.codec),
                  (unsigned long long)h.dp_count, (unsigned long long)stats.unmatched);
      std::printf("  position error: max %.3g, mean %.3g of the bounding diagonal\n", max_pos, mean_pos);
      std::printf("  frame error: max %.4f degrees\n", stats.max_frame_degrees);
      std::printf("  curvature error: max %.4f relative (|k| below %.3g counts as %.3g)\n",
                  stats.max_curvature_relative, floor, floor);
      std::printf("  colour mismatches: %llu\n", (unsigned long long)stats.colour_mismatches);
    }
    return 0;
  }

  const std::uint64_t raw_bytes = h.dp_count * dp::k_raw_dp_bytes;
  const double bytes_per_dp = h.dp_count ? double(store.value().file_bytes()) / double(h.dp_count) : 0.0;
  if (json) {
    nlohmann::json j = {
        {"file", path},
        {"model", h.model_name},
        {"version", std::to_string(h.version_major) + "." + std::to_string(h.version_minor)},
        {"codec", dp::codec_name(h.codec)},
        {"dps", h.dp_count},
        {"patches", h.patch_count},
        {"chunks", h.chunk_count},
        {"epsilon", h.epsilon},
        {"delta", h.delta},
        {"bounds_min", {h.bounds_min.x, h.bounds_min.y, h.bounds_min.z}},
        {"bounds_max", {h.bounds_max.x, h.bounds_max.y, h.bounds_max.z}},
        {"origin", {h.origin.x, h.origin.y, h.origin.z}},
        {"file_bytes", store.value().file_bytes()},
        {"raw_bytes", raw_bytes},
        {"bytes_per_dp", bytes_per_dp},
        {"nonfinite", nonfinite},
        {"bad_chunks", bad_chunks},
        {"verified", verify && bad_chunks == 0},
    };
    j["level_count"] = h.level_count;
    j["levels"] = nlohmann::json::array();
    for (std::uint32_t l = 0; l < h.level_count; ++l) {
      j["levels"].push_back(level_figures(view, l));
      if (holes) j["levels"].back()["holes_fraction"] = level_holes[l].fraction();
    }
    if (!select.view.empty()) j["selection"] = selection_figures(view, store.value().file_bytes(), select);
    if (holes) {
      j["holes_fraction"] = holes->fraction();
      j["holes_samples"] = holes->samples;
      j["holes_uncovered"] = holes->uncovered;
      j["holes_grid"] = holes_grid;
    }
    // The store's note (store_note.hpp): JSON as the tools write it, else its text.
    if (const std::string& note = store.value().view().note(); !note.empty()) {
      nlohmann::json parsed = nlohmann::json::parse(note, nullptr, false);
      j["note"] = parsed.is_discarded() ? nlohmann::json(note) : parsed;
    }
    std::cout << j.dump() << "\n";
  } else {
    std::printf("%s: model %s, format %u.%u, codec %s\n", path.c_str(), h.model_name.c_str(), h.version_major,
                h.version_minor, dp::codec_name(h.codec));
    if (const std::string& note = store.value().view().note(); !note.empty()) std::printf("  note: %s\n", note.c_str());
    std::printf("  %llu DPs in %u chunks (%u patches), epsilon %g, delta %g\n", (unsigned long long)h.dp_count,
                h.chunk_count, h.patch_count, h.epsilon, h.delta);
    // %.17g: the origin is exact in the file, and every position is relative to it.
    std::printf("  origin %.17g, %.17g, %.17g (positions and bounds are relative to it)\n", h.origin.x, h.origin.y,
                h.origin.z);
    std::printf("  %llu bytes on disk, %.2f bytes/DP (raw %llu bytes, %.1f%%)\n",
                (unsigned long long)store.value().file_bytes(), bytes_per_dp, (unsigned long long)raw_bytes,
                raw_bytes ? 100.0 * double(store.value().file_bytes()) / double(raw_bytes) : 0.0);
    std::printf("  non-finite DPs: %llu, damaged chunks: %zu\n", (unsigned long long)nonfinite, bad_chunks);
    for (std::uint32_t l = 0; h.level_count > 1 && l < h.level_count; ++l) {
      const nlohmann::json f = level_figures(view, l);
      std::printf("  level %u: %llu nodes, %llu DPs, %llu bytes, geometric error %.3g (epsilon %g, delta %g)", l,
                  f["nodes"].get<unsigned long long>(), f["dps"].get<unsigned long long>(),
                  f["bytes"].get<unsigned long long>(), f["geometric_error"].get<double>(), f["epsilon"].get<double>(),
                  f["delta"].get<double>());
      if (holes) std::printf(", holes fraction %.3g", level_holes[l].fraction());
      std::printf("\n");
    }
    if (!select.view.empty()) std::printf("  selection: %s\n", selection_figures(view, store.value().file_bytes(), select).dump().c_str());
    if (holes)
      std::printf("  holes%s: %llu of %llu surface samples uncovered (fraction %.3g, %d x %d per patch)\n",
                  h.level_count > 1 ? " (finest level)" : "", (unsigned long long)holes->uncovered,
                  (unsigned long long)holes->samples, holes->fraction(),
                  holes_grid, holes_grid);
  }
  if (bad_chunks > 0 || (verify && nonfinite > 0)) return 2;
  return 0;
}
