// The chunk-encoding step the store builders share: every chunk encoded
// (encode_chunk_dps) on its own thread into its own slot, so the store is
// byte for byte the one-thread store, and the header's bounds taken from the
// decoded chunks.
#pragma once

#include <dp/clip_table.hpp>
#include <dp/parallel.hpp>
#include <dp/progress.hpp>
#include <dp/store_builder.hpp>

#include <glm/common.hpp>

#include <string>

namespace dp::builder_detail {

// Encodes chunk i, dps_of(i), against h into contents.payloads[i], filling
// contents.chunks[i] (which holds its ids, and its epsilon and delta where
// they are not the header's); progress as chunks are handed out. The first
// failure in chunk order is returned, named "`what` i: ...".
template <class DpsOf>
Status encode_chunks(const StoreHeader& h, StoreContents& contents, const DpsOf& dps_of, const std::string& what,
                     const ProgressFn& progress = {}) {
  const std::size_t n = contents.chunks.size();
  // A store without an edge-clipped DP is written as 1.3, byte for byte
  // what this build wrote before clips (no clip table in any payload);
  // h is contents.header in every caller.
  bool clipped = false;
  for (std::size_t i = 0; i < n && !clipped; ++i)
    for (const DifferentialPoint& q : dps_of(i)) clipped |= is_clipped(q);
  if (!clipped && contents.header.version_minor >= k_clip_table_store_minor)
    contents.header.version_minor = k_clip_table_store_minor - 1;
  contents.payloads.assign(n, {});
  std::vector<Status> status(n);
  parallel_for(
      n, default_thread_count(),
      [&](std::size_t i) {
        Result<std::vector<std::uint8_t>> r = encode_chunk_dps(h, dps_of(i), contents.chunks[i]);
        if (r) contents.payloads[i] = std::move(r).value();
        else status[i] = make_error(r.error().code, what + " " + std::to_string(i) + ": " + r.error().message);
      },
      [&](std::size_t handed_out) { report(progress, double(handed_out) / double(n)); });
  for (const Status& s : status)
    if (!s) return s;
  return {};
}

// h's bounds: those of the decoded chunks that hold DPs (left as they are when none does).
inline void set_decoded_bounds(StoreHeader& h, std::span<const ChunkInfo> chunks) {
  bool first = true;
  for (const ChunkInfo& c : chunks) {
    if (c.dp_count == 0) continue;
    h.bounds_min = first ? glm::dvec3(c.bounds_min) : glm::min(h.bounds_min, glm::dvec3(c.bounds_min));
    h.bounds_max = first ? glm::dvec3(c.bounds_max) : glm::max(h.bounds_max, glm::dvec3(c.bounds_max));
    first = false;
  }
}

} // namespace dp::builder_detail
