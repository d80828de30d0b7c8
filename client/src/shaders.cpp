#include "shaders.hpp"

namespace dp::render::shaders {

const char* const common = R"glsl(
uniform vec3 u_eye;
uniform vec3 u_light;
uniform float u_shininess;
uniform float u_ambient;

vec3 safe_normalize(vec3 v) { return v * inversesqrt(max(dot(v, v), 1e-30)); }

// Blinn-Phong with unit n, l (to the light) and e (to the eye).
vec3 shade(vec3 n, vec3 l, vec3 e, vec3 kd, vec3 ks) {
  vec3 c = vec3(0.0);
  float n_dot_l = dot(n, l);
#ifdef LIGHT_DIFFUSE
  c += kd * (u_ambient + max(n_dot_l, 0.0));
#endif
#ifdef LIGHT_SPECULAR
  vec3 h = l + e; // zero when the light is exactly behind the eye's view: no highlight then
  if (n_dot_l > 0.0 && dot(h, h) > 1e-12) c += ks * pow(max(dot(n, normalize(h)), 0.0), u_shininess);
#endif
  return c;
}
)glsl";

// Each DP is an instanced rectangle [-lambda_u, lambda_u] x [-lambda_v, lambda_v]
// in its tangent plane, cut back on the sides its edge clip names
// (differential_point.hpp, clip_code): the quad is drawn clipped, and a ray
// whose paraboloid hit falls past a clipped side is discarded (past the edge
// there is no surface). The rectangle is only the footprint: each fragment
// casts its view ray onto the DP's osculating paraboloid
// z = (k_u u^2 + k_v v^2) / 2 and shades and depth-tests the point it hits.
// Tangent-plane depths would hand every pixel of a convex region to the DP
// whose plane stands farthest above the surface (the one farthest away), and
// rays that miss the paraboloid are what the rectangle overhangs past the
// surface's silhouette.
const char* const dp_vertex = R"glsl(
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_dir_u;
layout(location = 3) in vec3 a_dir_v;
layout(location = 4) in vec2 a_curvature;  // k_u, k_v
layout(location = 5) in vec2 a_half_width; // lambda_u, lambda_v
layout(location = 6) in vec3 a_diffuse;
layout(location = 7) in vec3 a_specular;
layout(location = 9) in uvec2 a_clip;      // edge clip codes, 4 bits a side
uniform mat4 u_view_projection;
uniform int u_map_count;
out vec2 v_uv;       // tangent-plane coordinates of the rectangle point
out vec3 v_to_light; // local frame, from the rectangle point
out vec3 v_to_eye;
out vec4 v_clip;     // clip position of the rectangle point
flat out vec4 v_clip_u; // clip-space images of the frame's axes (directions)
flat out vec4 v_clip_v;
flat out vec4 v_clip_n;
flat out vec2 v_k;
flat out float v_map_scale; // k_u, or 0 for a flat DP
flat out float v_rho;
flat out float v_layer;
flat out vec3 v_kd;
flat out vec3 v_ks;
flat out vec4 v_extent; // +u, -u, +v, -v: a clipped side's extent, 1e30 for a whole side
#ifdef WRITE_NORMALS
flat out mat3 v_frame;
#endif
void main() {
  vec2 corner = vec2((gl_VertexID & 1) != 0 ? 1.0 : -1.0, (gl_VertexID & 2) != 0 ? 1.0 : -1.0);
  uvec4 code = uvec4(a_clip.x & 15u, a_clip.x >> 4, a_clip.y & 15u, a_clip.y >> 4);
  vec4 extent = vec4(a_half_width.xxyy) * (vec4(15u - code) / 15.0);
  v_extent = mix(extent, vec4(1e30), equal(code, uvec4(0u)));
  vec2 uv = vec2(corner.x > 0.0 ? extent.x : -extent.y, corner.y > 0.0 ? extent.z : -extent.w);
  vec3 world = a_position + uv.x * a_dir_u + uv.y * a_dir_v;
  gl_Position = u_view_projection * vec4(world, 1.0);
  v_clip = gl_Position;
  v_clip_u = u_view_projection * vec4(a_dir_u, 0.0);
  v_clip_v = u_view_projection * vec4(a_dir_v, 0.0);
  v_clip_n = u_view_projection * vec4(a_normal, 0.0);
  v_uv = uv;
  mat3 to_local = transpose(mat3(a_dir_u, a_dir_v, a_normal));
  v_to_light = to_local * (u_light - world);
  v_to_eye = to_local * (u_eye - world);
  float k_u = a_curvature.x;
  // A DP whose normal turns by under a microradian across its rectangle is flat:
  // it sits at the map centre (normal e_z for every rho), and rho = k_v / k_u is never 0 / 0.
  bool flat_dp = abs(k_u) * max(a_half_width.x, a_half_width.y) < 1e-6;
  v_k = flat_dp ? vec2(0.0) : a_curvature;
  v_map_scale = flat_dp ? 0.0 : k_u;
  v_rho = flat_dp ? 1.0 : clamp(a_curvature.y / k_u, -1.0, 1.0);
  v_layer = round((v_rho + 1.0) * 0.5 * float(u_map_count - 1));
  v_kd = a_diffuse;
  v_ks = a_specular;
#ifdef WRITE_NORMALS
  v_frame = mat3(a_dir_u, a_dir_v, a_normal);
#endif
}
)glsl";

const char* const dp_fragment = R"glsl(
in vec2 v_uv;
in vec3 v_to_light;
in vec3 v_to_eye;
in vec4 v_clip;
flat in vec4 v_clip_u;
flat in vec4 v_clip_v;
flat in vec4 v_clip_n;
flat in vec2 v_k;
flat in float v_map_scale;
flat in float v_rho;
flat in float v_layer;
flat in vec3 v_kd;
flat in vec3 v_ks;
flat in vec4 v_extent;
#ifdef WRITE_NORMALS
flat in mat3 v_frame;
layout(location = 1) out vec4 o_normal;
#endif
layout(location = 0) out vec4 o_color;
uniform sampler2DArray u_maps;
uniform float u_map_extent; // a = sqrt(2 epsilon - epsilon^2)
uniform int u_map_count;
// Among overlapping DPs the one whose centre is nearest should win the depth
// test: its paraboloid is the closest fit there. Every hit is pushed away from
// the eye by this multiple of its paraboloid height |k_u| u^2 / 2 + |k_v| v^2 / 2,
// which grows with the distance from the DP's centre and is far below the gap
// between distinct sheets of the surface.
const float k_depth_push = 4.0;

float arcsin_ratio(float x) {
  x = clamp(x, -1.0, 1.0);
  float x2 = x * x;
  return abs(x) < 1e-3 ? 1.0 + x2 / 6.0 + 0.075 * x2 * x2 : asin(x) / x;
}

vec3 local_normal(vec2 map) {
#ifdef ANALYTIC
  float d = length(map);
  if (d <= 0.0) return vec3(0.0, 0.0, 1.0);
  float w = (map.x * map.x + v_rho * map.y * map.y) / d;
  float A = arcsin_ratio(w);
  return normalize(vec3(-A * map.x, -A * v_rho * map.y, 1.0));
#else
  // Addressing as documented in normal_maps.hpp: U linear, V compressed.
  float layer_rho = -1.0 + 2.0 * v_layer / float(u_map_count - 1);
  float q = map.y / (abs(map.y) + u_map_extent);
  vec3 tc = vec3(0.5 + 0.5 * map.x / u_map_extent, 0.5 + 0.5 * q * (1.0 + abs(layer_rho)), v_layer);
  return safe_normalize(texture(u_maps, tc).xyz * 2.0 - 1.0);
#endif
}

void main() {
  // The ray through this fragment, from the rectangle point q along unit d
  // (away from the eye): q + s d meets the paraboloid where
  // a s^2 + b s + c = 0. The root nearest s = 0, in the cancellation-free
  // form, is the visible hit; no real root means the ray passes outside the
  // paraboloid's silhouette.
  vec3 d = -safe_normalize(v_to_eye);
  float a = 0.5 * (v_k.x * d.x * d.x + v_k.y * d.y * d.y);
  float b = v_k.x * v_uv.x * d.x + v_k.y * v_uv.y * d.y - d.z;
  float c = 0.5 * dot(v_k, v_uv * v_uv);
  float disc = b * b - 4.0 * a * c;
  if (disc < 0.0) discard;
  float den = b + (b >= 0.0 ? 1.0 : -1.0) * sqrt(disc);
  float s = den != 0.0 ? -2.0 * c / den : 0.0;
  vec3 hit = vec3(v_uv, 0.0) + s * d;
  if (hit.x > v_extent.x || -hit.x > v_extent.y || hit.y > v_extent.z || -hit.y > v_extent.w) discard;
  vec3 n = local_normal(v_map_scale * hit.xy);
  float facing = v_to_eye.z >= 0.0 ? 1.0 : -1.0;
  float push = k_depth_push * 0.5 * dot(abs(v_k), hit.xy * hit.xy);
  vec4 clip = v_clip + (s * d.x) * v_clip_u + (s * d.y) * v_clip_v + (hit.z - facing * push) * v_clip_n;
  gl_FragDepth = clamp(0.5 + 0.5 * clip.z / clip.w, 0.0, 1.0);
  o_color = vec4(shade(n, safe_normalize(v_to_light - s * d), safe_normalize(v_to_eye - s * d), v_kd, v_ks), 1.0);
#ifdef WRITE_NORMALS
  o_normal = vec4(normalize(v_frame * n), 1.0);
#endif
}
)glsl";

const char* const splat_vertex = R"glsl(
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_dir_u;
layout(location = 6) in vec3 a_diffuse;
layout(location = 7) in vec3 a_specular;
layout(location = 8) in float a_radius;
uniform mat4 u_view_projection;
uniform vec3 u_camera_right;
uniform vec3 u_camera_up;
uniform float u_depth_offset; // push-back along the view ray, in radii
out vec2 v_disc;              // [-1, 1]^2 over the splat
out vec3 v_world;
flat out vec3 v_normal;
flat out vec3 v_kd;
flat out vec3 v_ks;
void main() {
  vec2 corner = vec2((gl_VertexID & 1) != 0 ? 1.0 : -1.0, (gl_VertexID & 2) != 0 ? 1.0 : -1.0);
  vec3 axis_1, axis_2;
#ifdef SPLAT_SQUARE
  axis_1 = u_camera_right;
  axis_2 = u_camera_up;
#else
  // The tangent disc projects to an ellipse whose major axis is the tangent
  // direction across the view ray and whose minor axis is perpendicular to it.
  vec3 to_eye = u_eye - a_position;
  vec3 across = cross(a_normal, to_eye);
  axis_1 = dot(across, across) > 1e-12 * dot(to_eye, to_eye) ? normalize(across) : a_dir_u;
  axis_2 = cross(a_normal, axis_1);
#endif
  vec3 world = a_position + a_radius * (corner.x * axis_1 + corner.y * axis_2);
  world += u_depth_offset * a_radius * safe_normalize(world - u_eye);
  gl_Position = u_view_projection * vec4(world, 1.0);
  v_disc = corner;
  v_world = world;
  v_normal = a_normal;
  v_kd = a_diffuse;
  v_ks = a_specular;
}
)glsl";

const char* const splat_fragment = R"glsl(
in vec2 v_disc;
in vec3 v_world;
flat in vec3 v_normal;
flat in vec3 v_kd;
flat in vec3 v_ks;
layout(location = 0) out vec4 o_color;
#ifdef WRITE_NORMALS
layout(location = 1) out vec4 o_normal;
#endif
#ifdef SPLAT_ELLIPSE
uniform sampler2D u_kernel; // weight over the unit disc, 0 outside
#endif
void main() {
  float weight = 1.0;
#ifdef SPLAT_ELLIPSE
  weight = texture(u_kernel, v_disc * 0.5 + 0.5).r;
  if (weight < 0.01) discard;
#endif
#ifdef DEPTH_ONLY
  o_color = vec4(0.0);
#else
  vec3 c = shade(v_normal, safe_normalize(u_light - v_world), safe_normalize(u_eye - v_world), v_kd, v_ks);
#ifdef ACCUMULATE
  o_color = vec4(c * weight, weight);
#else
  o_color = vec4(c, 1.0);
#endif
#ifdef WRITE_NORMALS
  o_normal = vec4(v_normal * weight, weight);
#endif
#endif
}
)glsl";

const char* const reference_vertex = R"glsl(
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_view_projection;
out vec3 v_world;
out vec3 v_normal;
void main() {
  gl_Position = u_view_projection * vec4(a_position, 1.0);
  v_world = a_position;
  v_normal = a_normal;
}
)glsl";

const char* const reference_fragment = R"glsl(
in vec3 v_world;
in vec3 v_normal;
layout(location = 0) out vec4 o_color;
#ifdef WRITE_NORMALS
layout(location = 1) out vec4 o_normal;
#endif
uniform vec3 u_kd;
uniform vec3 u_ks;
void main() {
  vec3 n = safe_normalize(v_normal);
  o_color = vec4(shade(n, safe_normalize(u_light - v_world), safe_normalize(u_eye - v_world), u_kd, u_ks), 1.0);
#ifdef WRITE_NORMALS
  o_normal = vec4(n, 1.0);
#endif
}
)glsl";

const char* const resolve_vertex = R"glsl(
void main() {
  vec2 p = vec2((gl_VertexID & 1) != 0 ? 3.0 : -1.0, (gl_VertexID & 2) != 0 ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)glsl";

// Normalises the ellipse path's weighted sums; pixels no splat reached stay background.
const char* const resolve_fragment = R"glsl(
layout(location = 0) out vec4 o_color;
uniform sampler2D u_accum_color;
#ifdef WRITE_NORMALS
layout(location = 1) out vec4 o_normal;
uniform sampler2D u_accum_normal;
#endif
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 sum = texelFetch(u_accum_color, p, 0);
  if (sum.a <= 0.0) discard;
  o_color = vec4(sum.rgb / sum.a, 1.0);
#ifdef WRITE_NORMALS
  o_normal = vec4(safe_normalize(texelFetch(u_accum_normal, p, 0).xyz), 1.0);
#endif
}
)glsl";

} // namespace dp::render::shaders
