# dp::mesh: triangle meshes and point clouds (PLY, OFF, STL, XYZ, LAS readers) and
# curvature estimated from them (k-d tree neighbourhoods, weighted jet fits,
# normal orientation by propagation).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
dp_add_library(mesh DEPENDS dp_surface dp_simplify PRIVATE Eigen3::Eigen nanoflann::nanoflann Threads::Threads)
