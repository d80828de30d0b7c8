// dpbench: the codec table. For each model: bytes per DP of raw, dpq, draco
// and meshopt on the same DPs at the same error bounds, encode speed (M DPs/s
// of wall time, on DP_THREADS threads: DP_THREADS=1 for one thread), decode
// speed on one thread and chunk by chunk on --threads threads (wall time),
// and the measured maximum errors; then dpq's
// size per coding order. Prints Markdown. With --paper, the paper's tables
// instead (dpbench_paper.hpp). With --single-level, one level of a hierarchy
// store written as a single-level store: the multiresolution benchmark's
// baseline (bench/multires.py).
#include "dpbench_paper.hpp"

#include <dp/codec.hpp>
#include <dp/compare.hpp>
#include <dp/model_io.hpp>
#include <dp/parallel.hpp>
#include <dp/sampling.hpp>
#include <dp/store_builder.hpp>
#include <dp/warp.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <glm/geometric.hpp>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct Case {
  std::string label;
  dp::SampledModel sampled;
};

double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

dp::SampledModel sample(const dp::Model& model, int grid) {
  dp::SamplingParams params;
  params.grid = grid;
  return dp::sample_model(model, params).value();
}

// Keeps a random `fraction` of each patch's DPs: an irregular sparse set, a
// stand-in for simplified output until simplification exists.
dp::SampledModel thin(const dp::SampledModel& s, double fraction, std::uint64_t seed) {
  dp::SampledModel out = s;
  out.dps.clear();
  out.patch_first = {0};
  std::uint64_t state = seed;
  for (std::size_t p = 0; p + 1 < s.patch_first.size(); ++p) {
    for (std::uint32_t i = s.patch_first[p]; i < s.patch_first[p + 1]; ++i) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      if (double(state >> 11) * 0x1.0p-53 < fraction) out.dps.push_back(s.dps[i]);
    }
    out.patch_first.push_back(std::uint32_t(out.dps.size()));
  }
  return out;
}

struct Row {
  double bytes_per_dp = 0, encode_mdps = 0, decode_mdps = 0, decode_threads_mdps = 0;
  dp::CompareStats errors;
  double diagonal = 1;
};

// DPs per second of wall time decoding every chunk, the chunks spread over
// `threads` threads (dp::parallel_for, each chunk into its own buffer, as a
// client's decode pool does), repeated for at least min_seconds.
double decode_on_threads(const dp::StoreContents& contents, unsigned threads, double min_seconds) {
  std::vector<std::vector<dp::DifferentialPoint>> out(contents.chunks.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i].resize(contents.chunks[i].dp_count);
  std::size_t dps = 0;
  for (const dp::ChunkInfo& c : contents.chunks) dps += c.dp_count;
  int rounds = 0;
  const auto t0 = Clock::now();
  do {
    dp::parallel_for(out.size(), threads, [&](std::size_t i) {
      if (!dp::decode_chunk_payload(contents.header, contents.payloads[i], out[i])) std::exit(1);
    });
    ++rounds;
  } while (seconds(t0) < min_seconds);
  return double(dps) * rounds / seconds(t0);
}

Row measure(const dp::SampledModel& s, dp::Codec codec, double min_seconds, unsigned threads) {
  const auto t_encode = Clock::now();
  const dp::StoreContents contents = dp::build_store_contents(s, "bench", codec).value();
  const double encode_s = seconds(t_encode);
  Row row;
  std::size_t bytes = dp::k_store_header_bytes;
  for (const auto& p : contents.payloads) bytes += p.size() + dp::k_store_chunk_entry_bytes;
  row.bytes_per_dp = double(bytes) / double(s.dps.size());
  row.encode_mdps = double(s.dps.size()) / encode_s * 1e-6;
  const dp::StoreHeader& h = contents.header;
  row.diagonal = glm::length(h.bounds_max - h.bounds_min);
  std::vector<dp::DifferentialPoint> out;
  for (std::size_t i = 0; i < contents.chunks.size(); ++i) {
    out.resize(contents.chunks[i].dp_count);
    if (dp::Status st = dp::decode_chunk_payload(h, contents.payloads[i], out); !st) {
      std::fprintf(stderr, "dpbench: %s\n", st.error().describe().c_str());
      std::exit(1);
    }
    const std::span<const dp::DifferentialPoint> ref(s.dps.data() + s.patch_first[i], contents.chunks[i].dp_count);
    dp::compare_dps(ref, out, dp::DpqErrorBounds{}.curvature_floor_fraction / row.diagonal, row.errors);
  }
  int rounds = 0;
  const auto t_decode = Clock::now();
  do {
    for (std::size_t i = 0; i < contents.chunks.size(); ++i) {
      out.resize(contents.chunks[i].dp_count);
      if (!dp::decode_chunk_payload(h, contents.payloads[i], out)) std::exit(1);
    }
    ++rounds;
  } while (seconds(t_decode) < min_seconds);
  row.decode_mdps = double(s.dps.size()) * rounds / seconds(t_decode) * 1e-6;
  row.decode_threads_mdps = decode_on_threads(contents, threads, min_seconds) * 1e-6;
  return row;
}

// --single-level: level `level` (-1: the finest) of the store at `in` written
// to `out` as a single-level store (level_store_contents); one JSON line of
// figures on stdout.
int write_single_level(const std::string& in, const std::string& out, int level) {
  dp::Result<dp::Store> store = dp::Store::open(in);
  if (!store) {
    std::fprintf(stderr, "dpbench: error: %s\n", store.error().describe().c_str());
    return 1;
  }
  const dp::StoreView& view = store.value().view();
  const std::uint32_t l = level < 0 ? view.header().level_count - 1 : std::uint32_t(level);
  dp::Result<dp::StoreContents> contents = dp::level_store_contents(view, l);
  if (!contents) {
    std::fprintf(stderr, "dpbench: error: %s: %s\n", in.c_str(), contents.error().describe().c_str());
    return 1;
  }
  dp::Result<std::vector<std::uint8_t>> bytes = dp::serialize_store(contents.value());
  if (!bytes) {
    std::fprintf(stderr, "dpbench: error: %s\n", bytes.error().describe().c_str());
    return 1;
  }
  if (dp::Status s = dp::write_file_atomic(out, bytes.value()); !s) {
    std::fprintf(stderr, "dpbench: error: %s\n", s.error().describe().c_str());
    return 1;
  }
  const nlohmann::json j = {{"input", in},
                            {"level", l},
                            {"output", out},
                            {"dps", contents.value().header.dp_count},
                            {"chunks", contents.value().header.chunk_count},
                            {"bytes", bytes.value().size()},
                            {"input_bytes", store.value().file_bytes()}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"Without --paper: bytes per DP, speed and errors of every codec on the shipped models (Markdown on stdout).\n"
               "With --paper: the paper's Table 1 and Table 2 and an error-against-time sweep, rendered headless at\n"
               "800 x 600, as CSV, JSON, PNG plots (gnuplot) and summary.md in --out (progress on stderr)."};
  double min_seconds = 0.3;
  bool quick = false;
  app.add_option("--min-seconds", min_seconds, "minimum decode timing per row")->capture_default_str();
  app.add_flag("--quick", quick, "small grids only (a smoke run)");
  unsigned threads = dp::default_thread_count();
  app.add_option("--threads", threads, "threads of the second decode column (default: DP_THREADS, else every core)")
      ->check(CLI::Range(1, 1024));
  bool paper = false;
  dp::bench::PaperOptions paper_options;
  CLI::Option* paper_flag = app.add_flag("--paper", paper, "the paper's tables instead of the codec table (under two "
                                                           "minutes with --quick)");
  app.add_option("--out", paper_options.out, "with --paper: output folder (default bench/results, with --quick bench/results/quick)")
      ->needs(paper_flag);
  app.add_option("--frames", paper_options.frames, "with --paper: frames per timed render, their median reported "
                                                   "(default 5, with --quick 3)")
      ->needs(paper_flag)->check(CLI::Range(1, 1000));
  std::string single_in, single_out;
  int single_level = -1;
  CLI::Option* single_flag =
      app.add_option("--single-level", single_in, "STORE: write one level of the hierarchy STORE as a single-level store "
                                                  "(one chunk per patch, as dpbuild --levels 1) to --output");
  app.add_option("-o,--output", single_out, "with --single-level: the store to write")->needs(single_flag);
  app.add_option("--level", single_level, "with --single-level: the level (default -1: the finest)")
      ->needs(single_flag)->check(CLI::Range(-1, 31));
  CLI11_PARSE(app, argc, argv);
  if (single_flag->count() > 0) {
    if (single_out.empty()) {
      std::fprintf(stderr, "dpbench: error: --single-level needs --output\n");
      return 1;
    }
    return write_single_level(single_in, single_out, single_level);
  }
  if (paper) {
    paper_options.quick = quick;
    paper_options.command_line = argv[0];
    for (int i = 1; i < argc; ++i) paper_options.command_line += std::string(" ") + argv[i];
    if (dp::Status s = dp::bench::run_paper(paper_options); !s) {
      std::fprintf(stderr, "dpbench: error: %s\n", s.error().describe().c_str());
      return 1;
    }
    return 0;
  }

  const dp::Model teapot = dp::builtin_model("teapot").value();
  const dp::Model warped = dp::warp_model(teapot, 1);
  const dp::Model bspline = dp::builtin_model("geomdl_surface01").value();
  const dp::Model sphere = dp::builtin_model("sphere8").value();
  const int dense = quick ? 20 : 70, sparse = quick ? 8 : 28;
  std::vector<Case> cases;
  cases.push_back({"teapot --grid " + std::to_string(dense) + " (unsimplified)", sample(teapot, dense)});
  cases.push_back({"teapot --grid " + std::to_string(sparse) + " (sparse proxy)", sample(teapot, sparse)});
  cases.push_back({"teapot --grid " + std::to_string(dense) + ", random 16.4% kept", thin(sample(teapot, dense), 0.164, 1)});
  cases.push_back({"warped teapot --grid " + std::to_string(dense), sample(warped, dense)});
  cases.push_back({"warped teapot --grid " + std::to_string(sparse), sample(warped, sparse)});
  cases.push_back({"geomdl_surface01 --grid " + std::to_string(quick ? 60 : 396), sample(bspline, quick ? 60 : 396)});
  cases.push_back({"geomdl_surface01 --grid " + std::to_string(quick ? 25 : 160), sample(bspline, quick ? 25 : 160)});
  cases.push_back({"sphere8 --grid " + std::to_string(dense), sample(sphere, dense)});

  std::printf("| model | DPs | codec | B/DP | vs dpq | encode M DP/s | decode M DP/s | decode M DP/s, %u threads | "
              "max pos err (diag) | max frame err (deg) | max curv err (rel) | colours |\n", threads);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    const dp::Codec codecs[] = {dp::Codec::raw, dp::Codec::dpq, dp::Codec::draco, dp::Codec::meshopt, dp::Codec::dpq_fast};
    Row rows[5];
    for (int k = 0; k < 5; ++k) rows[k] = measure(c.sampled, codecs[k], min_seconds, threads);
    for (int k = 0; k < 5; ++k) {
      const Row& r = rows[k];
      std::printf("| %s | %zu | %s | %.2f | %.2fx | %.2f | %.2f | %.2f | %.2e | %.3f | %.4f | %s |\n", c.label.c_str(),
                  c.sampled.dps.size(), dp::codec_name(codecs[k]), r.bytes_per_dp, r.bytes_per_dp / rows[1].bytes_per_dp,
                  r.encode_mdps, r.decode_mdps, r.decode_threads_mdps, r.errors.max_position_error / r.diagonal, r.errors.max_frame_degrees,
                  r.errors.max_curvature_relative, r.errors.colour_mismatches == 0 ? "exact" : "WRONG");
    }
    std::fflush(stdout);
  }

  // dpq coding order: what each order costs on its own (the codec keeps the smallest per chunk).
  std::printf("\n| model | dpq order | B/DP |\n|---|---|---|\n");
  for (const Case& c : cases) {
    for (auto [order, name] : {std::pair{dp::DpqOrder::input, "sampling order"}, std::pair{dp::DpqOrder::morton, "Morton"},
                               std::pair{dp::DpqOrder::chain, "nearest-neighbour chain"},
                               std::pair{dp::DpqOrder::best, "best per chunk"}}) {
      const dp::StoreContents contents = dp::build_store_contents(c.sampled, "bench", dp::Codec::dpq).value();
      std::size_t bytes = 0;
      for (std::size_t p = 0; p + 1 < c.sampled.patch_first.size(); ++p) {
        const std::span<const dp::DifferentialPoint> dps(c.sampled.dps.data() + c.sampled.patch_first[p],
                                                         c.sampled.patch_first[p + 1] - c.sampled.patch_first[p]);
        std::vector<std::uint8_t> payload;
        if (!dp::encode_dpq(dps, contents.header.dpq, {order}, payload)) return 1;
        bytes += payload.size();
      }
      std::printf("| %s | %s | %.3f |\n", c.label.c_str(), name, double(bytes) / double(c.sampled.dps.size()));
    }
  }
  return 0;
}
