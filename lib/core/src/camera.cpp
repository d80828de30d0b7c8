#include <dp/camera.hpp>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace dp {

glm::dmat4 view_matrix(const Camera& c) { return glm::lookAt(c.eye, c.target, c.up); }

Camera relative_camera(const Camera& world, const glm::dvec3& origin) {
  Camera c = world;
  c.eye -= origin;
  c.target -= origin;
  return c;
}

glm::dmat4 projection_matrix(const Camera& c) {
  return glm::perspective(glm::radians(c.fov_y_degrees), c.aspect, c.z_near, c.z_far);
}

Frustum make_frustum(const Camera& camera) {
  // Gribb & Hartmann: the planes are sums and differences of the rows of the clip matrix.
  const glm::dmat4 m = projection_matrix(camera) * view_matrix(camera);
  const glm::dvec4 row0(m[0][0], m[1][0], m[2][0], m[3][0]);
  const glm::dvec4 row1(m[0][1], m[1][1], m[2][1], m[3][1]);
  const glm::dvec4 row2(m[0][2], m[1][2], m[2][2], m[3][2]);
  const glm::dvec4 row3(m[0][3], m[1][3], m[2][3], m[3][3]);
  Frustum f;
  f.planes[0] = row3 + row0;
  f.planes[1] = row3 - row0;
  f.planes[2] = row3 + row1;
  f.planes[3] = row3 - row1;
  f.planes[4] = row3 + row2;
  f.planes[5] = row3 - row2;
  for (glm::dvec4& p : f.planes) p /= glm::length(glm::dvec3(p));
  return f;
}

bool box_outside_frustum(const Frustum& frustum, const glm::dvec3& lo, const glm::dvec3& hi) {
  for (const glm::dvec4& p : frustum.planes) {
    // The box corner farthest along the plane normal.
    const glm::dvec3 corner(p.x >= 0 ? hi.x : lo.x, p.y >= 0 ? hi.y : lo.y, p.z >= 0 ? hi.z : lo.z);
    if (glm::dot(glm::dvec3(p), corner) + p.w < 0.0) return true;
  }
  return false;
}

bool cone_faces_away(const glm::dvec3& lo, const glm::dvec3& hi, const glm::dvec3& axis, double cone_cos,
                     const glm::dvec3& eye) {
  if (!(cone_cos > 0.0)) return false;
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const double radius = 0.5 * glm::length(hi - lo);
  const glm::dvec3 to_eye = eye - centre;
  const double distance = glm::length(to_eye);
  if (distance <= radius) return false;
  // Directions from the box to the eye lie in a cone of half-angle phi around
  // to_eye; the normals in one of half-angle theta around axis. Every normal
  // faces away from every such direction iff the angle between the axes
  // exceeds 90 degrees + theta + phi.
  const double theta = std::acos(std::clamp(cone_cos, -1.0, 1.0));
  const double phi = std::asin(std::clamp(radius / distance, 0.0, 1.0));
  if (theta + phi >= 0.5 * M_PI) return false;
  const double cos_between = glm::dot(glm::normalize(axis), to_eye / distance);
  return cos_between < -std::sin(theta + phi);
}

double projected_radius_pixels(const Camera& camera, const glm::dvec3& lo, const glm::dvec3& hi,
                               double viewport_height) {
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const double radius = 0.5 * glm::length(hi - lo);
  const double distance = glm::length(centre - camera.eye);
  if (distance <= radius) return std::numeric_limits<double>::infinity();
  const double half_fov = 0.5 * glm::radians(camera.fov_y_degrees);
  // Angular radius of the sphere, in units of the half field of view, times half the viewport.
  return std::asin(radius / distance) / half_fov * 0.5 * viewport_height;
}

std::optional<UpAxis> parse_up_axis(std::string_view name) {
  if (name == "x") return UpAxis::x;
  if (name == "y") return UpAxis::y;
  if (name == "z") return UpAxis::z;
  return std::nullopt;
}

namespace {

// The rotation taking +z to the up axis: y up (x, y, z) -> (x, z, -y), a
// quarter turn about x; x up the cyclic (x, y, z) -> (z, x, y).
glm::dvec3 z_up_to(UpAxis up, const glm::dvec3& v) {
  switch (up) {
  case UpAxis::x: return {v.z, v.x, v.y};
  case UpAxis::y: return {v.x, v.z, -v.y};
  case UpAxis::z: break;
  }
  return v;
}

} // namespace

bool camera_for_view(std::string_view name, const glm::dvec3& lo, const glm::dvec3& hi, double aspect,
                     Camera& camera, UpAxis up_axis) {
  glm::dvec3 dir;
  glm::dvec3 up(0.0, 0.0, 1.0);
  if (name == "front") dir = {0, -1, 0};
  else if (name == "back") dir = {0, 1, 0};
  else if (name == "left") dir = {-1, 0, 0};
  else if (name == "right") dir = {1, 0, 0};
  else if (name == "top") dir = {0, 0, 1}, up = {0, 1, 0};
  else if (name == "bottom") dir = {0, 0, -1}, up = {0, 1, 0};
  else if (name == "three-quarter") dir = glm::normalize(glm::dvec3(0.6, -1.0, 0.55));
  else return false;
  dir = z_up_to(up_axis, dir);
  up = z_up_to(up_axis, up);
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * glm::length(hi - lo), 1e-12);
  camera.fov_y_degrees = 40.0;
  camera.aspect = aspect;
  // Fit the bounding sphere in the narrower of the two fields of view, with a margin.
  const double half_fov_y = 0.5 * glm::radians(camera.fov_y_degrees);
  const double half_fov_x = std::atan(std::tan(half_fov_y) * aspect);
  const double distance = 1.1 * radius / std::sin(std::min(half_fov_x, half_fov_y));
  camera.target = centre;
  camera.eye = centre + distance * dir;
  camera.up = up;
  fit_depth_range(camera, lo, hi);
  return true;
}

void fit_depth_range(Camera& camera, const glm::dvec3& box_min, const glm::dvec3& box_max) {
  const double radius = std::max(0.5 * glm::length(box_max - box_min), 1e-12);
  const double distance = glm::length(0.5 * (box_min + box_max) - camera.eye);
  camera.z_far = distance + 1.5 * radius;
  camera.z_near = std::max(distance - 1.5 * radius, 1e-4 * camera.z_far);
}

} // namespace dp
