# dp::builder: the bridge from a sampled model to a store (chunks encoded
# with a codec, the header filled in).
dp_add_library(builder DEPENDS dp_surface dp_codec)
