# dp::store: the .dps format (header, chunk table, payload ranges and
# checksums), atomic writes and the memory-mapped reader. Knows no codec.
dp_add_library(store DEPENDS dp_core)
