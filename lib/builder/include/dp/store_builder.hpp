// Turning sampled DPs into store contents: one chunk per patch, each encoded
// with the chosen codec.
#pragma once

#include <dp/codec_dpq.hpp>
#include <dp/sampling.hpp>
#include <dp/store.hpp>

#include <string>

namespace dp {

// dpq_bounds: the error bounds of a dpq store (the default is what dpbuild writes);
// progress: per chunk.
Result<StoreContents> build_store_contents(const SampledModel& sampled, const std::string& model_name, Codec codec,
                                           const DpqErrorBounds& dpq_bounds = {}, const ProgressFn& progress = {});

// Encodes one chunk's DPs against header h, with info.epsilon and
// info.delta in place of the header's where set (a coarser level's node), and
// describes (info: count, bounds, normal cone) the DPs a reader will decode
// from it, which a lossy codec moves a little: readers cull and validate with
// those. Reads only its arguments, so chunks may be encoded concurrently.
Result<std::vector<std::uint8_t>> encode_chunk_dps(const StoreHeader& h, std::span<const DifferentialPoint> dps,
                                                   ChunkInfo& info);

// One level of a hierarchy store (format 1.3) as a single-level store, as
// dpbuild --levels 1 lays one out: one chunk per patch (the level's nodes
// of patch p, in table order, are chunk p; a node carries the patch id of
// its first patch), every chunk a root and a leaf, the header's epsilon and
// delta those of the level. The DPs are decoded and encoded again with the
// source header's codec and dpq parameters, so a lossy codec moves them by
// at most its error bound again. The multiresolution benchmark streams this
// against the hierarchy: the same DPs, without the coarser levels.
// level < level_count, else invalid_argument; a damaged payload fails.
Result<StoreContents> level_store_contents(const StoreView& view, std::uint32_t level);

} // namespace dp
