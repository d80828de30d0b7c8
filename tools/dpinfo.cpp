// dpinfo: figures of an existing .dps store, optionally with a full checksum
// pass, its holes against the true surface (--holes), or its errors against
// another store of the same DPs (--compare).
#include <dp/codec.hpp>
#include <dp/compare.hpp>
#include <dp/coverage.hpp>
#include <dp/model_io.hpp>
#include <dp/parallel.hpp>
#include <dp/sampling.hpp>
#include <dp/store.hpp>

#include <glm/geometric.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <optional>
#include <iostream>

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
  std::vector<dp::DifferentialPoint> all;
  for (std::size_t i = 0; i < chunk_count; ++i) {
    if (!decoded[i]) {
      ++bad_chunks;
      std::fprintf(stderr, "dpinfo: error: %s\n", decoded[i].error().describe().c_str());
      continue;
    }
    for (const dp::DifferentialPoint& dp : chunks[i]) nonfinite += dp::is_finite(dp) ? 0 : 1;
    if (!holes_model.empty()) all.insert(all.end(), chunks[i].begin(), chunks[i].end());
    std::vector<dp::DifferentialPoint>().swap(chunks[i]); // a copy at most one chunk at a time
  }

  std::optional<dp::HolesReport> holes;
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
    dp::Result<dp::HolesReport> r =
        dp::count_holes(dp::relative_to(model.value(), h.origin), holes_grid, flip, all,
                        dp::default_coverage_tolerance(dp::control_bounds(model.value()).diagonal(), h.epsilon));
    if (!r) {
      std::fprintf(stderr, "dpinfo: error: %s\n", r.error().describe().c_str());
      return 1;
    }
    holes = r.value();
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
    if (holes)
      std::printf("  holes: %llu of %llu surface samples uncovered (fraction %.3g, %d x %d per patch)\n",
                  (unsigned long long)holes->uncovered, (unsigned long long)holes->samples, holes->fraction(),
                  holes_grid, holes_grid);
  }
  if (bad_chunks > 0 || (verify && nonfinite > 0)) return 2;
  return 0;
}
