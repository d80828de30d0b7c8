# dp::simplify: the coverage test, simplification by principal error, and the
# model checks (curvature against finite differences, holes).
dp_add_library(simplify DEPENDS dp_surface)
