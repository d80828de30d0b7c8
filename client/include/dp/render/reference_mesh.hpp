// The ground truth: a model's exact surface tessellated finely, with the
// analytic normal at every vertex. No GL: the renderer uploads it.
#pragma once

#include <dp/error.hpp>
#include <dp/patch.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace dp::render {

struct ReferenceVertex {
  glm::vec3 position;
  glm::vec3 normal; // unit
};

struct ReferenceMesh {
  std::vector<ReferenceVertex> vertices;
  std::vector<std::uint32_t> indices; // triangles
};

// Each patch on a (grid + 1) x (grid + 1) vertex lattice over its domain,
// edges included (collapsed edges get the exact limit normal). Normals face
// outward as dp::sample_model's default orientation does (positive signed
// volume), so reference and DP renders of a model agree. grid in [1, 4096].
// Positions are the model's: tessellate relative_to(model, store origin) to
// draw it with a store's DPs.
Result<ReferenceMesh> tessellate_model(const Model& model, int grid);

} // namespace dp::render
