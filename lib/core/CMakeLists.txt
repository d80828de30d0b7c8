# dp::core: the DP record and its rectangle rule, named errors, little-endian
# byte readers and writers, checksums, the camera, DP-set comparison.
dp_add_library(core DEPENDS glm::glm Threads::Threads PRIVATE PkgConfig::XXHASH)
