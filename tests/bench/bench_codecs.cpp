// Chunk codecs, one thread: decode speed of every codec and dpq's encode speed
// (with the estimated candidate, and encoding every candidate), in M DPs/s of
// thread CPU time (counter dps_per_s; the Time column is wall time, CPU the
// thread's), on three teapot sets: the default store (`dpbuild teapot`:
// simplified, 12,572 DPs of grid 70's 156,800), the dense grid 70 (chunks of
// 4,900 DPs) and the sparse grid 28. After the runs, a table of dpq against raw
// and meshopt + zstd from this same run: speed ratios and bytes per DP.
#include <dp/codec.hpp>
#include <dp/codec_dpq.hpp>
#include <dp/model_builder.hpp>
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>
#include <dp/store_builder.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace {

enum Set : int { simplified = 0, dense = 1, sparse = 2 };
const char* set_name(int set) { return set == simplified ? "default store" : set == dense ? "grid 70" : "grid 28"; }

// The DPs of a set, built once per process.
const dp::SampledModel& dps_of(int set) {
  static std::map<int, dp::SampledModel> cache;
  auto it = cache.find(set);
  if (it != cache.end()) return it->second;
  const dp::Model teapot = dp::builtin_model("teapot").value();
  dp::SampledModel s;
  if (set == simplified) {
    // The single level's DPs (one chunk a patch), as docs/codecs.md's figures were measured.
    dp::BuildOptions options;
    options.hierarchy = false;
    s = dp::build_store(teapot, options).value().stored;
  } else {
    dp::SamplingParams params;
    params.grid = set == dense ? 70 : 28;
    s = dp::sample_model(teapot, params).value();
  }
  return cache.emplace(set, std::move(s)).first->second;
}

const dp::StoreContents& store_of(int set, dp::Codec codec) {
  static std::map<std::pair<int, int>, dp::StoreContents> cache;
  const auto key = std::make_pair(set, int(codec));
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  return cache.emplace(key, dp::build_store_contents(dps_of(set), "teapot", codec).value()).first->second;
}

double bytes_per_dp(const dp::StoreContents& c) {
  std::size_t bytes = dp::k_store_header_bytes, dps = 0;
  for (std::size_t i = 0; i < c.payloads.size(); ++i)
    bytes += c.payloads[i].size() + dp::k_store_chunk_entry_bytes, dps += c.chunks[i].dp_count;
  return double(bytes) / double(dps);
}

void BM_Decode(benchmark::State& state) {
  const dp::Codec codec = dp::Codec(state.range(0));
  const int set = int(state.range(1));
  const dp::StoreContents& contents = store_of(set, codec);
  std::vector<dp::DifferentialPoint> out;
  std::size_t dps = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < contents.chunks.size(); ++i) {
      out.resize(contents.chunks[i].dp_count);
      if (!dp::decode_chunk_payload(contents.header, contents.payloads[i], out)) state.SkipWithError("decode failed");
      benchmark::DoNotOptimize(out.data());
      dps += out.size();
    }
  }
  state.SetLabel(std::string(dp::codec_name(codec)) + ", " + set_name(set));
  state.counters["dps_per_s"] = benchmark::Counter(double(dps), benchmark::Counter::kIsRate);
  state.counters["bytes_per_dp"] = bytes_per_dp(contents);
}
BENCHMARK(BM_Decode)
    ->ArgsProduct({{int(dp::Codec::raw), int(dp::Codec::dpq), int(dp::Codec::draco), int(dp::Codec::meshopt),
                    int(dp::Codec::dpq_fast)},
                   {simplified, dense, sparse}})
    ->Unit(benchmark::kMillisecond);

// dpq encoding, chunk by chunk: argument 0 the candidate from the estimate
// (the default), 1 every candidate encoded and the smallest kept, 2 the
// estimated candidate in the fast profile (payload format 4).
void BM_EncodeDpq(benchmark::State& state) {
  const bool exhaustive = state.range(0) == 1;
  const dp::DpqProfile profile = state.range(0) == 2 ? dp::DpqProfile::fast : dp::DpqProfile::compact;
  const int set = int(state.range(1));
  const dp::SampledModel& s = dps_of(set);
  const dp::StoreHeader& header = store_of(set, dp::Codec::dpq).header;
  std::vector<std::uint8_t> payload;
  std::size_t dps = 0, bytes = 0;
  for (auto _ : state) {
    bytes = 0;
    for (std::size_t p = 0; p + 1 < s.patch_first.size(); ++p) {
      const std::span<const dp::DifferentialPoint> chunk(s.dps.data() + s.patch_first[p],
                                                         s.patch_first[p + 1] - s.patch_first[p]);
      payload.clear();
      if (!dp::encode_dpq(chunk, header.dpq, {dp::DpqOrder::best, exhaustive, profile}, payload))
        state.SkipWithError("encode failed");
      dps += chunk.size(), bytes += payload.size();
    }
  }
  state.SetLabel(std::string(exhaustive ? "every candidate" : "estimated candidate") +
                 (profile == dp::DpqProfile::fast ? " (fast)" : "") + ", " + set_name(set));
  state.counters["dps_per_s"] = benchmark::Counter(double(dps), benchmark::Counter::kIsRate);
  state.counters["payload_bytes_per_dp"] = double(bytes) / double(s.dps.size());
}
BENCHMARK(BM_EncodeDpq)->ArgsProduct({{0, 1, 2}, {simplified, dense, sparse}})->Unit(benchmark::kMillisecond);

// The console report, then dpq against raw and meshopt + zstd from the same run.
class RatioReporter : public benchmark::ConsoleReporter {
public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred || r.run_name.function_name != "BM_Decode") continue;
      const double cpu = r.GetAdjustedCPUTime(), wall = r.GetAdjustedRealTime();
      results_[r.report_label] = {
          r.counters.at("dps_per_s").value, cpu > 0 ? wall / cpu : 0.0, r.counters.at("bytes_per_dp").value};
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\ndpq decode against the baselines, this run (thread CPU time; wall/CPU shows the load; "
                "B/DP vs dpq: the fast profile's bytes against the default's):\n");
    std::printf("| set | codec | M DP/s | raw M DP/s | meshopt+zstd M DP/s | vs raw | vs meshopt | B/DP | B/DP vs dpq | "
                "meshopt B/DP | wall/CPU |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int set : {simplified, dense, sparse}) {
      const auto find = [&](dp::Codec c) {
        auto it = results_.find(std::string(dp::codec_name(c)) + ", " + set_name(set));
        return it == results_.end() ? Result{} : it->second;
      };
      const Result base = find(dp::Codec::dpq), r = find(dp::Codec::raw), m = find(dp::Codec::meshopt);
      if (r.rate <= 0 || m.rate <= 0) continue;
      for (dp::Codec c : {dp::Codec::dpq, dp::Codec::dpq_fast}) {
        const Result d = find(c);
        if (d.rate <= 0) continue;
        std::printf("| %s | %s | %.2f | %.1f | %.2f | %.3f | %.2f | %.3f | %.3f | %.2f | %.2f |\n", set_name(set),
                    dp::codec_name(c), d.rate * 1e-6, r.rate * 1e-6, m.rate * 1e-6, d.rate / r.rate, d.rate / m.rate,
                    d.bytes, base.bytes > 0 ? d.bytes / base.bytes : 0.0, m.bytes, d.wall_per_cpu);
      }
    }
  }

private:
  struct Result {
    double rate = 0, wall_per_cpu = 0, bytes = 0;
  };
  std::map<std::string, Result> results_;
};

} // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
