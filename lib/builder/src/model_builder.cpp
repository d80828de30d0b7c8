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

Result<BuiltStore> build_store(const Model& model, const BuildOptions& options, const BuildProgressFn& progress) {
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
