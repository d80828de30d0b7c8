// Samples the built-in sphere, builds a dpq store in memory with dp::builder,
// parses it with dp::store and decodes every chunk with dp::codec. Prints
// "ok DPS CHUNKS" and exits 0 when every decoded DP count matches the store's.
#include <dp/codec.hpp>
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>
#include <dp/store.hpp>
#include <dp/store_builder.hpp>

#include <cstdio>

int main() {
  dp::Result<dp::Model> model = dp::builtin_model("sphere8");
  if (!model) return std::fprintf(stderr, "%s\n", model.error().message.c_str()), 1;
  dp::SamplingParams params;
  params.grid = 10;
  dp::Result<dp::SampledModel> sampled = dp::sample_model(model.value(), params);
  if (!sampled) return std::fprintf(stderr, "%s\n", sampled.error().message.c_str()), 1;
  dp::Result<dp::StoreContents> contents = dp::build_store_contents(sampled.value(), "sphere8", dp::Codec::dpq);
  if (!contents) return std::fprintf(stderr, "%s\n", contents.error().message.c_str()), 1;
  dp::Result<std::vector<std::uint8_t>> bytes = dp::serialize_store(contents.value());
  if (!bytes) return std::fprintf(stderr, "%s\n", bytes.error().message.c_str()), 1;
  dp::Result<dp::StoreView> view = dp::StoreView::parse(bytes.value(), "in-memory store");
  if (!view) return std::fprintf(stderr, "%s\n", view.error().message.c_str()), 1;
  std::uint64_t decoded = 0;
  std::vector<dp::DifferentialPoint> dps;
  for (std::size_t i = 0; i < view.value().chunks().size(); ++i) {
    if (dp::Status s = dp::decode_chunk(view.value(), i, dps); !s)
      return std::fprintf(stderr, "%s\n", s.error().message.c_str()), 1;
    decoded += dps.size();
  }
  if (decoded != sampled.value().dps.size() || decoded != view.value().header().dp_count) {
    std::fprintf(stderr, "decoded %llu DPs of %zu sampled\n", (unsigned long long)decoded, sampled.value().dps.size());
    return 1;
  }
  std::printf("ok %llu %zu\n", (unsigned long long)decoded, view.value().chunks().size());
  return 0;
}
