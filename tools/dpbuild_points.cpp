// dpbuild's mesh and point-cloud path.
#include "dpbuild_points.hpp"

#include <dp/mesh_io.hpp>
#include <dp/hierarchy.hpp>
#include <dp/store_builder.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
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

nlohmann::json estimator_json(const CurvatureEstimate& e, const EstimatorParams& p, double seconds) {
  return {{"method", "jet fit, k-d tree neighbourhood"},
          {"degree", e.degree},
          {"passes", e.passes},
          {"threads", e.threads},
          {"radius", e.radius},
          {"radius_chosen", !(p.radius > 0) && !(p.radius_spacings > 0)},
          {"spacing", e.spacing},
          {"radius_spacings", e.spacing > 0 ? e.radius / e.spacing : 0.0},
          {"noise", e.noise},
          {"fallbacks", e.fallbacks},
          {"propagated_normals", e.propagated_normals},
          {"seconds", seconds},
          {"points_per_second", seconds > 0 ? double(e.frames.size()) / seconds : 0.0}};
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
  const SampledModel& s = sampled.value();
  const std::string name = std::filesystem::path(args.input).stem().string();
  std::vector<std::uint64_t> level_dps;
  Result<StoreContents> contents = StoreContents{};
  if (args.hierarchy.levels == 1) {
    contents = build_store_contents(s, name, args.codec);
  } else {
    Result<Hierarchy> h = build_dp_set_hierarchy(s.dps, s.epsilon, s.delta, s.origin, args.hierarchy);
    if (!h) return fail(h.error());
    for (const HierarchyLevel& l : h.value().levels) {
      std::uint64_t n = 0;
      for (const HierarchyNode& node : l.nodes) n += node.dps.size();
      level_dps.push_back(n);
    }
    contents = hierarchy_store_contents(h.value(), name, args.codec);
  }
  if (!contents) return fail(contents.error());
  if (level_dps.empty()) level_dps.push_back(s.dps.size());
  Result<std::vector<std::uint8_t>> bytes = serialize_store(contents.value());
  if (!bytes) return fail(bytes.error());
  if (Status st = write_file_atomic(args.output, bytes.value()); !st) return fail(st.error());
  const double seconds = seconds_since(t0);
  if (!args.quiet)
    std::fprintf(stderr, "dpbuild: wrote %s (%zu DPs, not simplified; %zu levels; %zu bytes, %zu chunks) in %.3f s\n",
                 args.output.c_str(), s.dps.size(), level_dps.size(), bytes.value().size(), contents.value().chunks.size(),
                 seconds);
  if (args.json) {
    const nlohmann::json j = {{"model", name},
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
                              {"simplified", false},
                              {"chunks", contents.value().chunks.size()},
                              {"levels", level_dps},
                              {"bytes", bytes.value().size()},
                              {"bytes_per_dp", double(bytes.value().size()) / double(s.dps.size())},
                              {"raw_bytes", s.dps.size() * k_raw_dp_bytes},
                              {"seconds", seconds},
                              {"estimator", estimator_json(e, args.estimator, seconds_estimate)}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

} // namespace dp::tools
