// Writes a seed corpus for fuzz_chunk_decoder (valid chunks of every fuzzed
// codec, in its input format) into the directory given as argv[1].
#include <dp/codec.hpp>
#include <dp/model_io.hpp>
#include <dp/sampling.hpp>
#include <dp/store_builder.hpp>

#include <cstdio>
#include <fstream>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: dp_fuzz_seeds DIR\n");
    return 1;
  }
  int written = 0;
  const dp::Codec codecs[] = {dp::Codec::raw, dp::Codec::dpq, dp::Codec::meshopt};
  for (const char* model : {"teapot", "sphere8", "geomdl_surface01"})
    for (int grid : {2, 5, 9, 30}) // 30: dense enough for dpq's row predictors
      for (int c = 0; c < 3; ++c) {
        dp::SamplingParams params;
        params.grid = grid;
        const dp::Result<dp::SampledModel> sampled = dp::sample_model(dp::builtin_model(model).value(), params);
        if (!sampled) {
          std::fprintf(stderr, "dp_fuzz_seeds: %s\n", sampled.error().describe().c_str());
          return 1;
        }
        const dp::SampledModel& s = sampled.value();
        dp::StoreHeader header;
        header.codec = codecs[c];
        header.epsilon = 0.1;
        header.delta = 0.05;
        header.bounds_min = s.patch_first.empty() ? glm::dvec3(0.0) : glm::dvec3(-2.0);
        header.bounds_max = glm::dvec3(2.0);
        if (header.codec == dp::Codec::dpq) header.dpq = dp::dpq_params_for(4.0);
        const std::span<const dp::DifferentialPoint> chunk(s.dps.data(), s.patch_first[1]);
        const dp::Result<std::vector<std::uint8_t>> encoded = dp::encode_chunk_payload(header, chunk);
        if (!encoded) {
          std::fprintf(stderr, "dp_fuzz_seeds: %s %d %s: %s\n", model, grid, dp::codec_name(codecs[c]),
                       encoded.error().describe().c_str());
          return 1;
        }
        const std::vector<std::uint8_t>& payload = encoded.value();
        const std::string path = std::string(argv[1]) + "/" + model + "_" + std::to_string(grid) + "_" +
                                 dp::codec_name(codecs[c]);
        std::ofstream f(path, std::ios::binary);
        const std::uint8_t head[3] = {std::uint8_t(c), std::uint8_t(chunk.size() & 0xFF), std::uint8_t(chunk.size() >> 8)};
        f.write(reinterpret_cast<const char*>(head), 3);
        f.write(reinterpret_cast<const char*>(payload.data()), std::streamsize(payload.size()));
        written += f.good() ? 1 : 0;
      }
  std::printf("dp_fuzz_seeds: %d seeds in %s\n", written, argv[1]);
  return written == 36 ? 0 : 1;
}
