#include <dp/model_builder.hpp>
#include <dp/store_builder.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace dp {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The stage's own progress function, bracketed by 0 and 1 at its ends.
ProgressFn stage_progress(const BuildProgressFn& progress, BuildStage stage) {
  if (!progress) return {};
  progress(stage, 0.0);
  return [&progress, stage](double f) { progress(stage, f); };
}

// Runs one stage: `run(ProgressFn)` returns a Result; the stage's progress is bracketed by 0 and,
// on success, 1, and `seconds` gets its wall time whether it succeeds or not.
template <class Run>
auto timed_stage(const BuildProgressFn& progress, BuildStage stage, double& seconds, Run&& run) {
  const Clock::time_point t = Clock::now();
  auto result = run(stage_progress(progress, stage));
  if (result && progress) progress(stage, 1.0);
  seconds = seconds_since(t);
  return result;
}

} // namespace

const char* build_stage_name(BuildStage stage) {
  switch (stage) {
  case BuildStage::sample: return "sample";
  case BuildStage::simplify: return "simplify";
  case BuildStage::encode: return "encode";
  }
  return "?";
}

namespace {

Result<BuiltStore> build_hierarchy_store(const Model& model, const BuildOptions& options,
                                         const BuildProgressFn& progress) {
  BuiltStore out;
  Result<Hierarchy> h = timed_stage(progress, BuildStage::simplify, out.seconds_simplify, [&](ProgressFn p) {
    return build_patch_hierarchy(model, options.sampling, options.simplify_params, options.hierarchy_params, p);
  });
  if (!h) return h.error();
  const HierarchyLevel& finest = h.value().levels.back();
  out.sampled_dps = finest.sampled_dps;
  for (const HierarchyLevel& l : h.value().levels) {
    out.level_dps.push_back(level_dp_count(l));
    double squares = 0;
    for (const HierarchyNode& n : l.nodes) squares += double(n.normal_error) * n.normal_error * double(n.dps.size());
    const double dps = double(std::max<std::uint64_t>(out.level_dps.back(), 1));
    out.level_normal_error_degrees.push_back(std::sqrt(squares / dps) * 180.0 / M_PI);
  }
  for (const HierarchyNode& node : finest.nodes) out.stored.dps.insert(out.stored.dps.end(), node.dps.begin(), node.dps.end());
  out.stored.patch_first = {0, std::uint32_t(out.stored.dps.size())};
  out.stored.epsilon = finest.epsilon;
  out.stored.delta = finest.delta;
  out.stored.grid = finest.grid;
  out.stored.flipped = h.value().flipped;
  out.stored.origin = h.value().origin;
  Result<StoreContents> contents = timed_stage(progress, BuildStage::encode, out.seconds_encode, [&](ProgressFn p) {
    return hierarchy_store_contents(h.value(), model.name, options.codec, options.dpq_bounds, p);
  });
  if (!contents) return contents.error();
  out.contents = std::move(contents).value();
  return out;
}

} // namespace

Result<BuiltStore> build_store(const Model& model, const BuildOptions& options, const BuildProgressFn& progress) {
  // One level (a small grid) is the classic store of one chunk per patch.
  if (options.hierarchy && options.simplify &&
      patch_hierarchy_levels(options.sampling.grid, options.hierarchy_params) > 1)
    return build_hierarchy_store(model, options, progress);
  BuiltStore out;
  SamplingParams sampling = options.sampling;
  sampling.dense = !options.simplify;
  Result<SampledModel> sampled = timed_stage(progress, BuildStage::sample, out.seconds_sample,
                                             [&](ProgressFn p) { return sample_model(model, sampling, p); });
  if (!sampled) return sampled.error();
  out.sampled_dps = sampled.value().dps.size();
  if (options.simplify) {
    Result<SimplifyResult> r = timed_stage(progress, BuildStage::simplify, out.seconds_simplify, [&](ProgressFn p) {
      return simplify(model, sampled.value(), options.simplify_params, p);
    });
    if (!r) return r.error();
    out.stored = select_dps(sampled.value(), r.value().kept);
    out.uncovered_witnesses = r.value().uncovered_witnesses;
  } else {
    out.stored = std::move(sampled).value();
  }
  Result<StoreContents> contents = timed_stage(progress, BuildStage::encode, out.seconds_encode, [&](ProgressFn p) {
    return build_store_contents(out.stored, model.name, options.codec, options.dpq_bounds, p);
  });
  if (!contents) return contents.error();
  out.contents = std::move(contents).value();
  return out;
}

} // namespace dp
