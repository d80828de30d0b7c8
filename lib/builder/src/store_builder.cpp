#include "chunk_encoding.hpp"

#include <dp/codec.hpp>
#include <dp/store_builder.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <string>

namespace dp {

Result<std::vector<std::uint8_t>> encode_chunk_dps(const StoreHeader& h, std::span<const DifferentialPoint> dps,
                                                   ChunkInfo& info) {
  StoreHeader node = h;
  if (info.epsilon > 0.0) node.epsilon = info.epsilon;
  if (info.delta > 0.0) node.delta = info.delta;
  Result<std::vector<std::uint8_t>> payload = encode_chunk_payload(node, dps);
  if (!payload) return payload.error();
  std::vector<DifferentialPoint> decoded(dps.size());
  if (Status s = decode_chunk_payload(node, payload.value(), decoded); !s)
    return make_error(s.error().code, "round trip: " + s.error().message);
  describe_chunk(decoded, info);
  return payload;
}

Result<StoreContents> build_store_contents(const SampledModel& sampled, const std::string& model_name, Codec codec,
                                           const DpqErrorBounds& dpq_bounds, const ProgressFn& progress) {
  if (model_name.size() >= k_store_model_name_bytes)
    return make_error(ErrorCode::invalid_argument, "model name '" + model_name + "' is longer than 63 bytes");
  if (sampled.patch_first.empty() || sampled.patch_first.back() != sampled.dps.size())
    return make_error(ErrorCode::invalid_argument, "patch ranges do not cover the DPs");
  StoreContents contents;
  StoreHeader& h = contents.header;
  h.codec = codec;
  h.model_name = model_name;
  h.epsilon = sampled.epsilon;
  h.delta = sampled.delta;
  h.origin = sampled.origin;
  h.patch_count = std::uint32_t(sampled.patch_first.size() - 1);
  h.dp_count = sampled.dps.size();
  if (!sampled.dps.empty()) {
    h.bounds_min = h.bounds_max = glm::dvec3(sampled.dps[0].position);
    for (const DifferentialPoint& dp : sampled.dps) {
      h.bounds_min = glm::min(h.bounds_min, glm::dvec3(dp.position));
      h.bounds_max = glm::max(h.bounds_max, glm::dvec3(dp.position));
    }
  }
  if (codec_has_dpq_params(codec)) h.dpq = dpq_params_for(std::max(glm::length(h.bounds_max - h.bounds_min), 1e-30), dpq_bounds);
  // Chunks are independent: each is encoded and round-tripped on its own
  // thread into its own slot, and the slots are gathered in chunk order, so
  // the store is byte for byte the one-thread store. Every chunk is encoded
  // against the same header (the baselines derive their error bounds from its
  // diagonal); the decoded bounds replace it at the end.
  const std::uint32_t chunks = std::uint32_t(sampled.patch_first.size() - 1);
  contents.chunks.resize(chunks);
  for (std::uint32_t p = 0; p < chunks; ++p) contents.chunks[p].chunk_id = contents.chunks[p].patch_id = p;
  const auto patch_dps = [&](std::size_t p) {
    return std::span<const DifferentialPoint>(sampled.dps.data() + sampled.patch_first[p],
                                              sampled.patch_first[p + 1] - sampled.patch_first[p]);
  };
  if (Status s = builder_detail::encode_chunks(h, contents, patch_dps, "patch", progress); !s) return s.error();
  glm::dvec3 decoded_min = h.bounds_min, decoded_max = h.bounds_max;
  for (std::uint32_t p = 0; p < chunks; ++p) {
    const ChunkInfo& info = contents.chunks[p];
    if (sampled.patch_first[p + 1] > sampled.patch_first[p]) {
      decoded_min = p == 0 ? glm::dvec3(info.bounds_min) : glm::min(decoded_min, glm::dvec3(info.bounds_min));
      decoded_max = p == 0 ? glm::dvec3(info.bounds_max) : glm::max(decoded_max, glm::dvec3(info.bounds_max));
    }
  }
  h.bounds_min = decoded_min;
  h.bounds_max = decoded_max;
  h.chunk_count = std::uint32_t(contents.chunks.size());
  return contents;
}

} // namespace dp
