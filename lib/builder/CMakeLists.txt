# dp::builder: the bridge from a model to a store: sampled DPs into encoded
# chunks and a header (store_builder), and the whole build, sample, simplify,
# encode, that dpbuild and dpserve share (model_builder).
dp_add_library(builder DEPENDS dp_simplify dp_codec)
