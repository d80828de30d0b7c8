#include <dp/render/frame_timing.hpp>
#include <dp/render/renderer.hpp>

#include <glm/trigonometric.hpp>

#include <algorithm>

namespace dp::render {

glm::vec3 frame_light_position(const Camera& camera, int frame, bool moving_light) {
  return default_light_position(camera, moving_light ? glm::radians(k_moving_light_degrees_per_frame) * frame : 0.0);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

} // namespace dp::render
