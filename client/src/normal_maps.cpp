#include <dp/render/normal_maps.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace dp::render {

double map_u_extent(double epsilon) { return std::sqrt(2.0 * epsilon - epsilon * epsilon); }

double layer_rho(int layer, int count) { return -1.0 + 2.0 * double(layer) / double(count - 1); }

glm::dvec2 map_coordinate(double U, double V, double rho_layer, double a) {
  const double q = V / (std::fabs(V) + a);
  return {0.5 * (U / a + 1.0), 0.5 * (q * (1.0 + std::fabs(rho_layer)) + 1.0)};
}

std::vector<std::uint16_t> make_normal_maps(const NormalMapParams& params) {
  const int count = params.count, size = params.size;
  const double a = map_u_extent(params.epsilon);
  std::vector<std::uint16_t> texels(std::size_t(count) * size * size * 4);
  std::size_t k = 0;
  for (int layer = 0; layer < count; ++layer) {
    const double rho = layer_rho(layer, count);
    for (int row = 0; row < size; ++row) {
      // Texel centres only, so q stays strictly inside (-1, 1) and V is finite.
      const double q = (2.0 * (row + 0.5) / size - 1.0) / (1.0 + std::fabs(rho));
      const double V = a * q / (1.0 - std::fabs(q));
      for (int col = 0; col < size; ++col) {
        const double U = a * (2.0 * (col + 0.5) / size - 1.0);
        const glm::dvec3 n = map_normal(U, V, rho);
        for (int c = 0; c < 3; ++c) texels[k++] = std::uint16_t(std::lround((n[c] + 1.0) * 0.5 * 65535.0));
        texels[k++] = 65535;
      }
    }
  }
  return texels;
}

} // namespace dp::render
