#include <dp/model_builder.hpp>
#include <dp/store_builder.hpp>

#include <chrono>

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

void end_stage(const BuildProgressFn& progress, BuildStage stage) {
  if (progress) progress(stage, 1.0);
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
  Clock::time_point t = Clock::now();
  Result<Hierarchy> h = build_patch_hierarchy(model, options.sampling, options.simplify_params,
                                              options.hierarchy_params, stage_progress(progress, BuildStage::simplify));
  if (!h) return h.error();
  end_stage(progress, BuildStage::simplify);
  out.seconds_simplify = seconds_since(t);
  const HierarchyLevel& finest = h.value().levels.back();
  out.sampled_dps = finest.sampled_dps;
  for (const HierarchyLevel& l : h.value().levels) {
    std::uint64_t n = 0;
    for (const HierarchyNode& node : l.nodes) n += node.dps.size();
    out.level_dps.push_back(n);
  }
  for (const HierarchyNode& node : finest.nodes) out.stored.dps.insert(out.stored.dps.end(), node.dps.begin(), node.dps.end());
  out.stored.patch_first = {0, std::uint32_t(out.stored.dps.size())};
  out.stored.epsilon = finest.epsilon;
  out.stored.delta = finest.delta;
  out.stored.grid = finest.grid;
  out.stored.flipped = h.value().flipped;
  out.stored.origin = h.value().origin;
  t = Clock::now();
  Result<StoreContents> contents = hierarchy_store_contents(h.value(), model.name, options.codec, options.dpq_bounds,
                                                            stage_progress(progress, BuildStage::encode));
  if (!contents) return contents.error();
  end_stage(progress, BuildStage::encode);
  out.contents = std::move(contents).value();
  out.seconds_encode = seconds_since(t);
  return out;
}

} // namespace

Result<BuiltStore> build_store(const Model& model, const BuildOptions& options, const BuildProgressFn& progress) {
  // One level (a small grid) is the classic store of one chunk per patch.
  if (options.hierarchy && options.simplify &&
      patch_hierarchy_levels(options.sampling.grid, options.hierarchy_params) > 1)
    return build_hierarchy_store(model, options, progress);
  BuiltStore out;
  Clock::time_point t = Clock::now();
  Result<SampledModel> sampled = sample_model(model, options.sampling, stage_progress(progress, BuildStage::sample));
  if (!sampled) return sampled.error();
  end_stage(progress, BuildStage::sample);
  out.seconds_sample = seconds_since(t);
  out.sampled_dps = sampled.value().dps.size();
  if (options.simplify) {
    t = Clock::now();
    Result<SimplifyResult> r = simplify(model, sampled.value(), options.simplify_params,
                                        stage_progress(progress, BuildStage::simplify));
    if (!r) return r.error();
    end_stage(progress, BuildStage::simplify);
    out.stored = select_dps(sampled.value(), r.value().kept);
    out.uncovered_witnesses = r.value().uncovered_witnesses;
    out.seconds_simplify = seconds_since(t);
  } else {
    out.stored = std::move(sampled).value();
  }
  t = Clock::now();
  Result<StoreContents> contents = build_store_contents(out.stored, model.name, options.codec, options.dpq_bounds,
                                                        stage_progress(progress, BuildStage::encode));
  if (!contents) return contents.error();
  end_stage(progress, BuildStage::encode);
  out.contents = std::move(contents).value();
  out.seconds_encode = seconds_since(t);
  return out;
}

} // namespace dp
