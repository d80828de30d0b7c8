// dpbuild's mesh and point-cloud path.
#include "dpbuild_points.hpp"

#include <dp/codec.hpp>
#include <dp/mesh_io.hpp>
#include <dp/point_simplify.hpp>
#include <dp/store_builder.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <optional>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace dp::tools {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int fail(const Error& e) {
  std::fprintf(stderr, "dpbuild: error: %s\n", e.describe().c_str());
  return 1;
}

const char* orientation_of(const PointSet& ps, const CurvatureEstimate& e) {
  if (ps.is_mesh()) return "mesh winding";
  if (!e.propagated_normals) return "the file's normals";
  return e.fit_points < e.frames.size()
             ? "PCA normals, minimum spanning tree over the fit subsample's 10-nearest graph, from the topmost point; "
               "every other point agrees with its nearest subsample point"
             : "PCA normals, minimum spanning tree over the 10-nearest graph, from the topmost point";
}

// The settings that made the frames, as printed with --json and kept in the store's note.
nlohmann::json estimator_settings(const PointSet& ps, const CurvatureEstimate& e, const EstimatorParams& p) {
  return {{"method", "weighted jet fit in the local frame"},
          {"neighbourhood", "k-d tree, every point within the radius (the nearest 12 or 20 where fewer)"},
          {"orientation", orientation_of(ps, e)},
          {"degree", e.degree},
          {"passes", e.passes},
          {"radius", e.radius},
          {"radius_chosen", !(p.radius > 0) && !(p.radius_spacings > 0)},
          {"spacing", e.spacing},
          {"radius_spacings", e.spacing > 0 ? e.radius / e.spacing : 0.0},
          {"fit_points", e.fit_points},
          {"points", ps.positions.size()}};
}

nlohmann::json estimator_json(const PointSet& ps, const CurvatureEstimate& e, const EstimatorParams& p, double seconds) {
  nlohmann::json j = estimator_settings(ps, e, p);
  j.update({
          {"threads", e.threads},
          {"noise", e.noise},
          {"fallbacks", e.fallbacks},
          {"propagated_normals", e.propagated_normals},
          {"seconds", seconds},
          {"points_per_second", seconds > 0 ? double(e.frames.size()) / seconds : 0.0}});
  return j;
}

// The holes check of a written store, level by level (each level taken whole
// must cover the input: hierarchy.hpp): a level's DPs decoded, the witnesses
// none of them covers counted (count_holes_at, at the level's epsilon), and
// the non-finite DPs of every level.
struct PointCheck {
  HolesReport holes;                 // the finest level
  std::vector<HolesReport> levels;   // coarse to fine
  std::uint64_t nonfinite = 0;
  std::uint64_t uncovered_any_level() const {
    std::uint64_t n = 0;
    for (const HolesReport& h : levels) n += h.uncovered;
    return n;
  }
};

Result<PointCheck> check_point_store(const std::string& path, const PointSet& ps, const CurvatureEstimate& e) {
  Result<Store> store = Store::open(path);
  if (!store) return store.error();
  const StoreView& view = store.value().view();
  const std::vector<SurfaceSample> samples = witness_samples(point_set_witnesses(ps, e, view.header().origin));
  PointCheck c;
  std::vector<DifferentialPoint> level, chunk;
  for (std::uint32_t l = 0; l < view.header().level_count; ++l) {
    const LevelRange r = level_range(view.chunks(), l);
    level.clear();
    double epsilon = view.header().epsilon;
    for (std::uint32_t i = r.first; i < r.end; ++i) {
      if (Status st = decode_chunk(view, i, chunk); !st) return st.error();
      level.insert(level.end(), chunk.begin(), chunk.end());
      if (view.chunks()[i].epsilon > 0) epsilon = view.chunks()[i].epsilon;
    }
    for (const DifferentialPoint& d : level) c.nonfinite += is_finite(d) ? 0 : 1;
    c.levels.push_back(count_holes_at(samples, level, default_coverage_tolerance(point_set_diagonal(ps), epsilon)));
  }
  if (!c.levels.empty()) c.holes = c.levels.back();
  return c;
}

// The store's contents: one level, or the hierarchy over the simplified DPs,
// every level covering the input's witnesses.
Result<StoreContents> point_store_contents(const SampledModel& s, const PointSet& ps, const CurvatureEstimate& e,
                                           const std::string& name, const PointBuildArgs& args,
                                           std::vector<std::size_t>& level_dps) {
  level_dps.clear();
  if (!args.hierarchy) {
    level_dps.push_back(s.dps.size());
    return build_store_contents(s, name, args.codec);
  }
  const std::vector<SurfaceSample> surface = witness_samples(point_set_witnesses(ps, e, s.origin));
  Result<Hierarchy> h = build_dp_set_hierarchy(s.dps, s.epsilon, s.delta, s.origin, args.hierarchy_params, surface);
  if (!h) return h.error();
  for (const HierarchyLevel& l : h.value().levels) level_dps.push_back(level_dp_count(l));
  return hierarchy_store_contents(h.value(), name, args.codec);
}

} // namespace

int build_point_set_store(const PointBuildArgs& args) {
  const auto t0 = std::chrono::steady_clock::now();
  Result<PointSet> set = load_point_set(args.input);
  if (!set) return fail(set.error());
  const PointSet& ps = set.value();
  if (!args.quiet)
    std::fprintf(stderr, "dpbuild: %s: %zu points, %zu triangles\n", args.input.c_str(), ps.positions.size(), ps.triangles.size());
  const auto t_est = std::chrono::steady_clock::now();
  Result<CurvatureEstimate> est = estimate_curvature(ps, args.estimator);
  if (!est) return fail(est.error());
  const double seconds_estimate = seconds_since(t_est);
  const CurvatureEstimate& e = est.value();
  if (!args.quiet)
    std::fprintf(stderr, "dpbuild: curvature estimated in %.3f s: radius %.4g (%.2f spacings), noise %.3g, %zu fallbacks\n",
                 seconds_estimate, e.radius, e.spacing > 0 ? e.radius / e.spacing : 0.0, e.noise, e.fallbacks);
  Result<SampledModel> sampled = sample_point_set(ps, e, args.sampling);
  if (!sampled) return fail(sampled.error());
  const auto t_simplify = std::chrono::steady_clock::now();
  PointSimplifyStats stats;
  const CoverResult& cover = stats.cover;
  if (args.simplify) {
    sampled = simplify_point_samples(ps, e, sampled.value(), args.cover, &stats);
    if (!sampled) return fail(sampled.error());
    if (!args.quiet)
      std::fprintf(stderr, "dpbuild: simplified against %llu witnesses (%zu DPs added where no point's DP reached, %llu left uncovered): %zu of %zu DPs kept in %.3f s\n",
                   (unsigned long long)cover.witnesses, stats.added_dps, (unsigned long long)cover.uncovered_witnesses,
                   sampled.value().dps.size(), ps.positions.size(), seconds_since(t_simplify));
  }
  const double seconds_simplify = args.simplify ? seconds_since(t_simplify) : 0.0;
  const SampledModel& s = sampled.value();
  const std::string name = std::filesystem::path(args.input).stem().string();
  std::vector<std::size_t> level_dps;
  Result<StoreContents> contents = point_store_contents(s, ps, e, name, args, level_dps);
  if (!contents) return fail(contents.error());
  contents.value().note = nlohmann::json{{"estimator", estimator_settings(ps, e, args.estimator)}}.dump();
  Result<std::vector<std::uint8_t>> bytes = serialize_store(contents.value());
  if (!bytes) return fail(bytes.error());
  if (Status st = write_file_atomic(args.output, bytes.value()); !st) return fail(st.error());
  const double seconds = seconds_since(t0);
  if (!args.quiet)
    std::fprintf(stderr, "dpbuild: wrote %s (%zu DPs in the finest of %zu levels%s; %zu bytes, %zu chunks) in %.3f s\n",
                 args.output.c_str(), s.dps.size(), level_dps.size(), args.simplify ? "" : ", not simplified",
                 bytes.value().size(), contents.value().chunks.size(), seconds);
  std::optional<PointCheck> check;
  if (args.check) {
    Result<PointCheck> c = check_point_store(args.output, ps, e);
    if (!c) return fail(c.error());
    check = c.value();
    if (!args.quiet)
      std::fprintf(stderr, "dpbuild: check: %llu of %llu witnesses uncovered by the finest level, %llu by the coarser ones, %llu non-finite DPs\n",
                   (unsigned long long)check->holes.uncovered, (unsigned long long)check->holes.samples,
                   (unsigned long long)(check->uncovered_any_level() - check->holes.uncovered),
                   (unsigned long long)check->nonfinite);
  }
  if (args.json) {
    std::size_t all_dps = 0;
    for (std::size_t n : level_dps) all_dps += n;
    nlohmann::json j = {{"model", name},
                        {"input", args.input},
                        {"output", args.output},
                        {"kind", ps.is_mesh() ? "mesh" : "cloud"},
                        {"points", ps.positions.size()},
                        {"triangles", ps.triangles.size()},
                        {"codec", codec_name(args.codec)},
                        {"epsilon", s.epsilon},
                        {"delta", s.delta},
                        {"origin", {s.origin.x, s.origin.y, s.origin.z}},
                        {"dps", s.dps.size()},
                        {"levels", level_dps},
                        {"simplified", args.simplify},
                        {"chunks", contents.value().chunks.size()},
                        {"bytes", bytes.value().size()},
                        // per DP of every level, as dpinfo counts them
                        {"bytes_per_dp", double(bytes.value().size()) / double(all_dps)},
                        {"raw_bytes", s.dps.size() * k_raw_dp_bytes},
                        {"seconds", seconds},
                        {"estimator", estimator_json(ps, e, args.estimator, seconds_estimate)}};
    if (args.simplify)
      j["simplify"] = {{"method", "greedy cover of the witnesses"},
                       {"witnesses", cover.witnesses},
                       {"uncovered_witnesses", cover.uncovered_witnesses},
                       {"added_dps", stats.added_dps},
                       {"seconds", seconds_simplify}};
    if (check) {
      j["holes_samples"] = check->holes.samples;
      j["holes_uncovered"] = check->holes.uncovered;
      j["holes_fraction"] = check->holes.fraction();
      nlohmann::json per_level = nlohmann::json::array();
      for (const HolesReport& h : check->levels)
        per_level.push_back({{"uncovered", h.uncovered}, {"holes_fraction", h.fraction()}});
      j["holes_levels"] = per_level;
      j["nonfinite_dps"] = check->nonfinite;
    }
    std::cout << j.dump() << "\n";
  }
  return check && (check->uncovered_any_level() > 0 || check->nonfinite > 0) ? 3 : 0;
}

} // namespace dp::tools
