# dp::codec: the chunk codecs (raw, dpq, and the Draco and meshopt baselines)
# behind one entry point, and chunk decoding from a store.
dp_add_library(codec DEPENDS dp_store
  PRIVATE zstd::libzstd_shared draco::draco meshoptimizer::meshoptimizer)
# dpq's encoder and decoder must round their predictions identically: no
# fused multiply-add contraction, whatever the compiler's default.
set_source_files_properties(src/codec_dpq.cpp src/curvature_code.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
