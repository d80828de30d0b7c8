#include <dp/codec.hpp>
#include <dp/codec_draco.hpp>
#include <dp/codec_dpq.hpp>
#include <dp/codec_meshopt.hpp>
#include <dp/codec_raw.hpp>

#include <dp/clip_table.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <string>

namespace dp {
namespace {

bool has_clip_table(const StoreHeader& header) { return header.version_minor >= k_clip_table_store_minor; }

// Decodes the codec's bytes alone (no clip table).
Status decode_codec_bytes(const StoreHeader& header, std::span<const std::uint8_t> payload,
                          std::span<DifferentialPoint> out) {
  switch (header.codec) {
  case Codec::raw: return decode_raw(payload, header.epsilon, header.delta, out);
  case Codec::dpq: // either reads every dpq payload format: the payload says which it is
  case Codec::dpq_fast: return decode_dpq(payload, header.dpq, header.epsilon, header.delta, out);
  case Codec::draco: return decode_draco(payload, header.epsilon, header.delta, out);
  case Codec::meshopt: return decode_meshopt(payload, header.epsilon, header.delta, out);
  }
  return make_error(ErrorCode::unknown_codec, "codec id " + std::to_string(std::uint32_t(header.codec)));
}

// Where each clipped DP of dps went in the codec's decoded order: dpq and
// Draco reorder a chunk, so the decoded chunk is searched for the DP nearest
// each clipped one (same side: normals within 90 degrees), in a window along
// x that widens until one is found; each decoded DP is taken once.
Result<std::vector<ClipEntry>> clip_entries(const StoreHeader& header, std::span<const DifferentialPoint> dps,
                                            std::span<const std::uint8_t> codec_bytes) {
  std::vector<ClipEntry> entries;
  const bool reorders = header.codec == Codec::dpq || header.codec == Codec::draco;
  bool any = false;
  for (const DifferentialPoint& dp : dps) any |= is_clipped(dp);
  if (!any) return entries;
  if (!reorders) {
    for (std::size_t i = 0; i < dps.size(); ++i)
      if (is_clipped(dps[i])) entries.push_back(ClipEntry{std::uint32_t(i), {dps[i].clip[0], dps[i].clip[1]}});
    return entries;
  }
  StoreHeader h = header;
  h.epsilon = h.epsilon > 0.0 ? h.epsilon : 1.0;
  h.delta = h.delta > 0.0 ? h.delta : 1.0;
  std::vector<DifferentialPoint> decoded(dps.size());
  if (Status s = decode_codec_bytes(h, codec_bytes, decoded); !s) return s.error();
  std::vector<std::uint32_t> by_x(decoded.size());
  for (std::uint32_t i = 0; i < by_x.size(); ++i) by_x[i] = i;
  std::sort(by_x.begin(), by_x.end(), [&](std::uint32_t a, std::uint32_t b) {
    return decoded[a].position.x < decoded[b].position.x || (decoded[a].position.x == decoded[b].position.x && a < b);
  });
  float extent = 0.0f;
  for (const DifferentialPoint& dp : dps) extent = std::max(extent, glm::length(dp.position - dps[0].position));
  std::vector<bool> taken(decoded.size(), false);
  for (const DifferentialPoint& q : dps) {
    if (!is_clipped(q)) continue;
    std::int64_t best = -1;
    for (float r = std::max(1e-5f * extent, 1e-30f); best < 0; r *= 4.0f) {
      auto lo = std::lower_bound(by_x.begin(), by_x.end(), q.position.x - r,
                                 [&](std::uint32_t i, float x) { return decoded[i].position.x < x; });
      float best_d2 = INFINITY;
      for (auto it = lo; it != by_x.end() && decoded[*it].position.x <= q.position.x + r; ++it) {
        const DifferentialPoint& d = decoded[*it];
        const glm::vec3 e = d.position - q.position;
        if (taken[*it] || glm::dot(d.normal, q.normal) <= 0.0f || glm::dot(e, e) >= best_d2) continue;
        best_d2 = glm::dot(e, e), best = *it;
      }
      if (best < 0 && r > 4.0f * extent + 1.0f) { // no unused DP on q's side at all: take the nearest unused one
        for (std::uint32_t i = 0; i < decoded.size(); ++i)
          if (!taken[i]) { best = i; break; }
        if (best < 0) return make_error(ErrorCode::corrupt, "clip table: no decoded DP left");
      }
    }
    taken[std::size_t(best)] = true;
    entries.push_back(ClipEntry{std::uint32_t(best), {q.clip[0], q.clip[1]}});
  }
  std::sort(entries.begin(), entries.end(), [](const ClipEntry& a, const ClipEntry& b) { return a.index < b.index; });
  return entries;
}

} // namespace

namespace {

Result<std::vector<std::uint8_t>> encode_codec_bytes(const StoreHeader& header,
                                                       std::span<const DifferentialPoint> dps) {
  std::vector<std::uint8_t> out;
  switch (header.codec) {
  case Codec::raw: encode_raw(dps, out); return out;
  case Codec::dpq:
  case Codec::dpq_fast: {
    DpqEncodeOptions options;
    options.profile = header.codec == Codec::dpq_fast ? DpqProfile::fast : DpqProfile::compact;
    if (Status s = encode_dpq(dps, header.dpq, options, out); !s) return s.error();
    return out;
  }
  case Codec::draco:
    if (Status s = encode_draco(dps, baseline_bounds_for(header), out); !s) return s.error();
    return out;
  case Codec::meshopt:
    if (Status s = encode_meshopt(dps, baseline_bounds_for(header), out); !s) return s.error();
    return out;
  }
  return make_error(ErrorCode::unknown_codec, "codec id " + std::to_string(std::uint32_t(header.codec)));
}

} // namespace

Result<std::vector<std::uint8_t>> encode_chunk_payload(const StoreHeader& header,
                                                       std::span<const DifferentialPoint> dps) {
  Result<std::vector<std::uint8_t>> out = encode_codec_bytes(header, dps);
  if (!out || !has_clip_table(header)) return out;
  Result<std::vector<ClipEntry>> entries = clip_entries(header, dps, out.value());
  if (!entries) return entries.error();
  append_clip_table(std::span<const ClipEntry>(entries.value()), out.value());
  return out;
}

Status decode_chunk_payload(const StoreHeader& header, std::span<const std::uint8_t> payload,
                            std::span<DifferentialPoint> out) {
  if (!has_clip_table(header)) return decode_codec_bytes(header, payload, out);
  std::vector<ClipEntry> entries;
  Result<std::size_t> codec_bytes = read_clip_table(payload, out.size(), entries);
  if (!codec_bytes) return codec_bytes.error();
  if (Status s = decode_codec_bytes(header, payload.first(codec_bytes.value()), out); !s) return s;
  apply_clip_table(entries, out);
  return {};
}


Status decode_chunk_payload(const StoreHeader& header, const ChunkInfo& info, std::span<const std::uint8_t> payload,
                            std::vector<DifferentialPoint>& out) {
  if (Status s = check_payload_holds(header.codec, info.dp_count, payload.size(), header.version_minor); !s) return s;
  out.resize(info.dp_count);
  if (info.epsilon > 0.0 && info.delta > 0.0 && (info.epsilon != header.epsilon || info.delta != header.delta)) {
    // A node of a coarser level: its DPs' widths come from its own epsilon and delta.
    StoreHeader node = header;
    node.epsilon = info.epsilon;
    node.delta = info.delta;
    return decode_chunk_payload(node, payload, out);
  }
  return decode_chunk_payload(header, payload, out);
}

Status decode_chunk(const StoreView& view, std::size_t i, std::vector<DifferentialPoint>& out) {
  if (Status s = view.verify_chunk(i); !s) return s;
  Status s = decode_chunk_payload(view.header(), view.chunks()[i], view.payload(i), out);
  if (!s) return make_error(s.error().code, view.source() + ": chunk " + std::to_string(i) + ": " + s.error().message);
  return {};
}

} // namespace dp
