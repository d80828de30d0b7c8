// One entry point for every chunk codec of a store (Codec in store.hpp):
// encode a chunk's DPs into a payload, decode a payload into DPs. Used by
// readers of a store file (decode_chunk) and by anything that holds a payload outside a
// store (a network client).
#pragma once

#include <dp/differential_point.hpp>
#include <dp/error.hpp>
#include <dp/store.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace dp {

// Encodes one chunk with header.codec and its parameters (header.dpq for
// dpq; epsilon and delta are not needed to encode). dpq and draco may reorder
// the DPs of the chunk; raw and meshopt keep their order.
Result<std::vector<std::uint8_t>> encode_chunk_payload(const StoreHeader& header,
                                                       std::span<const DifferentialPoint> dps);

// Decodes exactly out.size() DPs (the chunk's dp_count) from a payload, with
// header.codec, header.dpq, header.epsilon and header.delta (half-widths are
// recomputed from the decoded curvatures). Checksums are the caller's job;
// everything else is validated here, so damaged input gives a named error,
// never garbage reported as success. On error out holds unspecified values.
Status decode_chunk_payload(const StoreHeader& header, std::span<const std::uint8_t> payload,
                            std::span<DifferentialPoint> out);


// Verifies the checksum of chunk i of a store, then decodes it into out
// (resized); errors name the store and the chunk.
Status decode_chunk(const StoreView& view, std::size_t i, std::vector<DifferentialPoint>& out);

// For chunks that arrive without their store file (streamed): checks
// info.dp_count against the payload size, resizes out to it, then decodes
// as above. A count from the network never allocates more than its payload justifies.
// A node with its own epsilon and delta (info.epsilon, info.delta: a coarser
// level of a hierarchy, store.hpp) decodes with those instead of the header's.
Status decode_chunk_payload(const StoreHeader& header, const ChunkInfo& info, std::span<const std::uint8_t> payload,
                            std::vector<DifferentialPoint>& out);

} // namespace dp
