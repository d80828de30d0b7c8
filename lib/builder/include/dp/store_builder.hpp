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

} // namespace dp
