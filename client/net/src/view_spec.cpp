#include <dp/net/view_spec.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <charconv>
#include <string>

namespace dp::net {

Result<protocol::View> view_for_spec(std::string_view spec, const StoreHeader& model, std::uint32_t width,
                                     std::uint32_t height, UpAxis up) {
  const std::size_t at = spec.find('@');
  const std::string_view name = spec.substr(0, at);
  double factor = 1.0;
  if (at != std::string_view::npos) {
    const std::string_view f = spec.substr(at + 1);
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), factor);
    if (ec != std::errc() || end != f.data() + f.size() || !(factor > 0.0 && factor <= 100.0))
      return make_error(ErrorCode::invalid_argument, "view '" + std::string(spec) + "': distance factor '" +
                                                         std::string(f) + "' is not a number in (0, 100]");
  }
  protocol::View view;
  view.viewport_width = width;
  view.viewport_height = height;
  Camera& c = view.camera;
  if (width == 0 || height == 0 || !camera_for_view(name, model.bounds_min, model.bounds_max, double(width) / height, c, up))
    return make_error(ErrorCode::invalid_argument,
                      "view '" + std::string(spec) +
                          "': expected front, back, left, right, top, bottom or three-quarter, optionally @FACTOR");
  c.eye = c.target + factor * (c.eye - c.target);
  fit_depth_range(c, model.bounds_min, model.bounds_max);
  return view;
}

} // namespace dp::net
