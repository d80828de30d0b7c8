#include <dp/codec.hpp>
#include <dp/codec_draco.hpp>
#include <dp/codec_dpq.hpp>
#include <dp/codec_meshopt.hpp>
#include <dp/codec_raw.hpp>

#include <string>

namespace dp {

Result<std::vector<std::uint8_t>> encode_chunk_payload(const StoreHeader& header,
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

Status decode_chunk_payload(const StoreHeader& header, std::span<const std::uint8_t> payload,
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


Status decode_chunk_payload(const StoreHeader& header, const ChunkInfo& info, std::span<const std::uint8_t> payload,
                            std::vector<DifferentialPoint>& out) {
  if (Status s = check_payload_holds(header.codec, info.dp_count, payload.size()); !s) return s;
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
