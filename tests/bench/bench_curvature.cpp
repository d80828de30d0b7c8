// Curvature estimation throughput on 2 threads, points per second, from
// points in to DPs out (estimate_curvature then sample_point_set): a jittered
// torus mesh (32k vertices) and torus clouds (100k points, clean and with
// noise 0.1 spacing, where the chosen radius is about 12 spacings).
// A benchmark, not a test: the 200k points/s is read off here.
// points_per_s is wall clock (the machine's other load counts against it);
// points_per_cpu_s divides by the process's CPU time over both threads, so
// twice it is what 2 threads give with two free cores and no serial part;
// cpu_us_per_point is the same CPU time per point, in microseconds.
#include "../unit/mesh_fixtures.hpp"

#include <dp/point_sampling.hpp>

#include <benchmark/benchmark.h>

#include <ctime>

namespace {

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

void run(benchmark::State& state, const dp::test::TruthSet& ts) {
  dp::EstimatorParams p;
  p.threads = 2;
  const double cpu0 = process_cpu_seconds();
  double radius_spacings = 0;
  for (auto _ : state) {
    dp::Result<dp::CurvatureEstimate> e = dp::estimate_curvature(ts.set, p);
    radius_spacings = e.value().radius / e.value().spacing;
    dp::Result<dp::SampledModel> dps = dp::sample_point_set(ts.set, e.value(), {});
    benchmark::DoNotOptimize(dps.value().dps.data());
  }
  state.counters["points"] = double(ts.set.positions.size());
  state.counters["radius_spacings"] = radius_spacings;
  const double points = double(ts.set.positions.size()) * double(state.iterations());
  state.counters["points_per_s"] = benchmark::Counter(points, benchmark::Counter::kIsRate);
  const double cpu = process_cpu_seconds() - cpu0;
  state.counters["points_per_cpu_s"] = points / cpu;
  state.counters["cpu_us_per_point"] = 1e6 * cpu / points;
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
