// The ground truth of a triangle mesh input: its own triangles, with
// area-weighted vertex normals interpolated across them. No GL.
#pragma once

#include <dp/point_set.hpp>
#include <dp/render/reference_mesh.hpp>

namespace dp::render {

// The mesh with positions relative to origin (pass the store's origin, or
// point_set_origin(mesh) to draw it alone). Normals follow the triangles'
// winding, as the curvature estimate's do. Fails (invalid_argument) for a
// set without triangles: a cloud has no reference surface.
Result<ReferenceMesh> reference_from_mesh(const PointSet& mesh, const glm::dvec3& origin);

} // namespace dp::render
