// Curvature estimation throughput on 2 threads, points per second: a jittered
// torus mesh (32k vertices) and torus clouds (100k points, clean and with
// noise 0.1 spacing, where the chosen radius is about 12 spacings).
// A benchmark, not a test: the 200k points/s is read off here.
#include "../unit/mesh_fixtures.hpp"

#include <benchmark/benchmark.h>

namespace {

void run(benchmark::State& state, const dp::test::TruthSet& ts) {
  dp::EstimatorParams p;
  p.threads = 2;
  for (auto _ : state) {
    dp::Result<dp::CurvatureEstimate> e = dp::estimate_curvature(ts.set, p);
    benchmark::DoNotOptimize(e.value().frames.data());
  }
  state.counters["points"] = double(ts.set.positions.size());
  state.counters["points_per_s"] =
      benchmark::Counter(double(ts.set.positions.size()) * double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_TorusMesh32k(benchmark::State& state) { run(state, dp::test::torus_mesh(113, 283, 0.3)); }
void BM_TorusCloud100k(benchmark::State& state) { run(state, dp::test::torus_cloud(100000, 0.0)); }
void BM_TorusCloud100kNoisy(benchmark::State& state) {
  run(state, dp::test::torus_cloud(100000, 0.1 * std::sqrt(4 * dp::test::k_pi * dp::test::k_pi * 0.4 / 100000)));
}

} // namespace

BENCHMARK(BM_TorusMesh32k)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TorusCloud100k)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TorusCloud100kNoisy)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

BENCHMARK_MAIN();
