// A pinhole camera and the visibility tests both the server (what to send)
// and the renderer (what to draw) use: view-frustum culling of a box and
// back-face culling of a normal cone. Double precision, right-handed,
// OpenGL clip conventions (z in [-w, w]).
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <optional>
#include <string_view>

namespace dp {

struct Camera {
  glm::dvec3 eye{0.0, -10.0, 0.0};
  glm::dvec3 target{0.0};
  glm::dvec3 up{0.0, 0.0, 1.0};
  double fov_y_degrees = 40.0; // vertical field of view
  double aspect = 4.0 / 3.0;   // width / height
  double z_near = 0.1, z_far = 100.0;
};

glm::dmat4 view_matrix(const Camera& camera);
glm::dmat4 projection_matrix(const Camera& camera);

// The camera in the frame whose origin sits at world `origin` (eye and target
// minus origin, in double). Renderers and servers take cameras in a store's
// frame, so the view matrix, and every float the GPU sees, holds positions
// relative to the store's origin, not world coordinates that round at 1e6.
Camera relative_camera(const Camera& world, const glm::dvec3& origin);

// The six inward-facing planes (a,b,c,d), a point p inside when a p.x + b p.y + c p.z + d >= 0.
struct Frustum {
  glm::dvec4 planes[6];
};
Frustum make_frustum(const Camera& camera);

// True when the axis-aligned box lies entirely outside one frustum plane
// (conservative: a box reported inside may still be invisible).
bool box_outside_frustum(const Frustum& frustum, const glm::dvec3& box_min, const glm::dvec3& box_max);

// True when every point of the box with every normal of the cone (axis,
// cos_half_angle) faces away from the eye, so none of it can be seen from
// there. Conservative: a cone with cos_half_angle <= 0 (half-angle >= 90
// degrees) or an eye inside the box's bounding sphere never faces away.
bool cone_faces_away(const glm::dvec3& box_min, const glm::dvec3& box_max, const glm::dvec3& cone_axis,
                     double cone_cos_half_angle, const glm::dvec3& eye);

// Radius in pixels of the box's bounding sphere projected at the viewport
// height; infinite when the eye is inside the sphere.
double projected_radius_pixels(const Camera& camera, const glm::dvec3& box_min, const glm::dvec3& box_max,
                               double viewport_height_pixels);

// Near and far planes that bracket the box's bounding sphere (1.5 radii about
// its centre) from camera.eye; the near plane stays at least 1e-4 of the far
// one, which keeps a 24-bit depth buffer's precision when the eye is inside.
void fit_depth_range(Camera& camera, const glm::dvec3& box_min, const glm::dvec3& box_max);

// The model axis the named views take as up: a y-up model (CAD, scans) seen
// with z up is viewed from the side and its "top" from the front.
enum class UpAxis : int { x = 0, y = 1, z = 2 };
// "x", "y" or "z"; nullopt otherwise.
std::optional<UpAxis> parse_up_axis(std::string_view name);

// A camera that frames the box from a named direction. With z up: "front"
// (-y), "back", "left" (-x), "right", "top" (+z), "bottom", "three-quarter"
// (front-right, above). Another up axis turns all of them by the rotation
// taking +z to it (y up: front looks from +z, top from +y; x up: top from +x),
// so every view keeps its meaning. Returns false for an unknown name;
// near/far bracket the box.
bool camera_for_view(std::string_view name, const glm::dvec3& box_min, const glm::dvec3& box_max, double aspect,
                     Camera& camera, UpAxis up_axis = UpAxis::z);

} // namespace dp
