// Models with open boundaries and creases for the edge-clip tests: made here,
// exact, so a test knows where every edge is.
#pragma once

#include <dp/patch.hpp>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace dp::test {

// A flat bilinear patch from `origin` along 2 eu and 2 ev; normal eu x ev.
inline Patch flat_face(glm::dvec3 origin, glm::dvec3 eu, glm::dvec3 ev) {
  const glm::dvec3 corners[] = {origin, origin + 2.0 * ev, origin + 2.0 * eu, origin + 2.0 * eu + 2.0 * ev};
  return make_bezier_patch(1, 1, corners).value();
}

// The cube [-1, 1]^3 without its top face: five flat Bezier patches, outward
// normals, four open edges around the top (z = 1) and eight 90-degree creases.
inline Model open_box() {
  Model m;
  m.name = "open_box";
  const glm::dvec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  m.patches.push_back(flat_face({-1, -1, -1}, y, x)); // bottom, -z
  m.patches.push_back(flat_face({1, -1, -1}, y, z));  // +x
  m.patches.push_back(flat_face({-1, -1, -1}, z, y)); // -x
  m.patches.push_back(flat_face({-1, 1, -1}, z, x));  // +y
  m.patches.push_back(flat_face({-1, -1, -1}, x, z)); // -y
  return m;
}

} // namespace dp::test
