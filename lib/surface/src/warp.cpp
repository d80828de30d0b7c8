#include <dp/sampling.hpp>
#include <dp/warp.hpp>

#include <glm/geometric.hpp>

#include <cmath>

namespace dp {
namespace {

// splitmix64: a portable, fully specified generator.
struct Random {
  std::uint64_t state;
  double next() { // uniform in [0, 1)
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
  glm::dvec3 unit() {
    for (;;) {
      const glm::dvec3 v(2 * next() - 1, 2 * next() - 1, 2 * next() - 1);
      const double l = glm::length(v);
      if (l > 0.1 && l <= 1.0) return v / l;
    }
  }
};

} // namespace

Model warp_model(const Model& model, std::uint64_t seed) {
  constexpr double k_two_pi = 6.283185307179586;
  const Bounds b = control_bounds(model);
  const glm::dvec3 centre = 0.5 * (b.min + b.max);
  const double diagonal = b.diagonal() > 0 ? b.diagonal() : 1.0;
  Random rng{seed};
  // A uniformly random rotation from a random unit quaternion.
  const glm::dvec3 axis = rng.unit();
  const double angle = k_two_pi * rng.next();
  const double c = std::cos(angle), s = std::sin(angle);
  const auto rotate = [&](const glm::dvec3& p) {
    return p * c + glm::cross(axis, p) * s + axis * (glm::dot(axis, p) * (1 - c));
  };
  glm::dvec3 dir[3];
  double phase[3];
  for (int k = 0; k < 3; ++k) dir[k] = rng.unit(), phase[k] = k_two_pi * rng.next();
  Model out = model;
  out.name = model.name + "_warp" + std::to_string(seed);
  for (Patch& patch : out.patches)
    for (glm::dvec4& h : patch.control) {
      const glm::dvec3 p = glm::dvec3(h) / h.w - centre;
      glm::dvec3 q = rotate(p) + centre;
      for (int k = 0; k < 3; ++k)
        q[k] += 0.03 * diagonal * std::sin(k_two_pi * 1.5 * glm::dot(p, dir[k]) / diagonal + phase[k]);
      h = glm::dvec4(q * h.w, h.w);
    }
  return out;
}

} // namespace dp
