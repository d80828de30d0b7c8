// Sampling + differential geometry throughput, DPs per second (wall clock),
// on one thread and on every core: range(1) is DP_THREADS (dp/parallel.hpp),
// 0 for the default (all cores). CPU time is the whole process's.
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

static void BM_SampleTeapot(benchmark::State& state) {
  const dp::Model model = dp::builtin_model("teapot").value();
  dp::SamplingParams params;
  params.grid = int(state.range(0));
  if (state.range(1) > 0) setenv("DP_THREADS", std::to_string(state.range(1)).c_str(), 1);
  else unsetenv("DP_THREADS");
  std::size_t dps = 0;
  for (auto _ : state) {
    dp::Result<dp::SampledModel> s = dp::sample_model(model, params);
    dps = s.value().dps.size();
    benchmark::DoNotOptimize(s.value().dps.data());
  }
  state.counters["dps"] = double(dps);
  state.counters["dps_per_s"] = benchmark::Counter(double(dps) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SampleTeapot)
    ->ArgsProduct({{70, 700}, {1, 0}})
    ->ArgNames({"grid", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

BENCHMARK_MAIN();
