// Seeded random bicubic Bezier patches for the pipeline stress tests: control
// points uniform in [-1, 1]^3, so the surfaces fold, self-intersect and hold
// flat, umbilic and near-singular points in every orientation.
#pragma once

#include <dp/model_io.hpp>
#include <dp/patch.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <random>
#include <vector>

namespace dp::test {

inline Model random_bicubic_model(int patches, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(-1.0, 1.0);
  Model model;
  model.name = "random";
  for (int p = 0; p < patches; ++p) {
    std::vector<glm::dvec3> pts;
    for (int i = 0; i < 16; ++i) pts.emplace_back(coord(rng), coord(rng), coord(rng));
    model.patches.push_back(make_bezier_patch(3, 3, pts).value());
  }
  return model;
}

} // namespace dp::test
