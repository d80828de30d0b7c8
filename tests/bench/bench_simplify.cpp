// Simplification throughput on the teapot, one thread (DP_THREADS=1), in
// seconds per million sampled DPs of CPU time (the process's, which on one
// thread is the thread's): the default tiles against one tile for the whole
// model (the single pass, tile_dps = 2^31), in the same run. range(0) is the
// grid, range(1) 1 for the default tiles, 0 for one tile. Sampling is outside
// the timed loop.
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>
#include <dp/simplify.hpp>

#include <benchmark/benchmark.h>

#include <cstdlib>

static void BM_SimplifyTeapot(benchmark::State& state) {
  setenv("DP_THREADS", "1", 1);
  const dp::Model model = dp::builtin_model("teapot").value();
  dp::SamplingParams sp;
  sp.grid = int(state.range(0));
  const dp::SampledModel sampled = dp::sample_model(model, sp).value();
  dp::SimplifyParams params;
  if (state.range(1) == 0) params.tile_dps = std::size_t(1) << 31;
  std::size_t kept = 0, tiles = 0;
  for (auto _ : state) {
    dp::Result<dp::SimplifyResult> r = dp::simplify(model, sampled, params);
    kept = r.value().kept.size();
    tiles = r.value().tiles;
    benchmark::DoNotOptimize(r.value().kept.data());
  }
  state.counters["sampled"] = double(sampled.dps.size());
  state.counters["kept"] = double(kept);
  state.counters["tiles"] = double(tiles);
  // CPU seconds per sampled DP (an inverted rate): 5u reads as 5 s per million.
  state.counters["cpu_s_per_dp"] =
      benchmark::Counter(double(sampled.dps.size()) * double(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SimplifyTeapot)
    ->ArgsProduct({{70, 140, 280}, {1, 0}})
    ->ArgNames({"grid", "tiles"})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime();

BENCHMARK_MAIN();
