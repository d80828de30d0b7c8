// The DP normal model and its precomputed normal maps (docs/dp-method.md,
// sections 5 and 11-12). No GL: the renderer uploads what this produces, and
// its shaders address the maps exactly as documented here.
//
// Map space. A DP with curvatures (k_u, k_v), rho = k_v / k_u, seen at tangent
// plane offset (u, v) has, in its local frame (dir_u, dir_v, normal), the
// normal n_m(U, V; rho) at (U, V) = k_u (u, v) (Lemma 1), where
//   w        = (U^2 + rho V^2) / sqrt(U^2 + V^2)        (w(0,0) = 0)
//   n_m      = normalize( -A(w) U, -A(w) rho V, 1 ),    A(x) = arcsin(x) / x
// with x clamped to [-1, 1] (the arcsin domain; only reached when epsilon > 0.293).
//
// Layout of the map set: `count` layers, layer l at rho_l = -1 + 2 l / (count - 1);
// each `size` x `size` texels. Texture coordinate (s, t) in [0, 1]^2:
//   U = a (2 s - 1),                a = sqrt(2 epsilon - epsilon^2) bounds |U| = |k_u| lambda_u
//   V = a q / (1 - |q|),            q = (2 t - 1) / (1 + |rho_l|)
// The V axis is compressed because |V| = |k_u| lambda_v is unbounded as rho -> 0.
// For |rho_l| = 1 it spans [-a, a], for rho_l -> 0 all of (-inf, inf); texels
// are densest near V = 0, where the normal turns fastest. The inverse, used
// by the shader: s = (U / a + 1) / 2, t = (q (1 + |rho_l|) + 1) / 2, q = V / (|V| + a).
#pragma once

#include <dp/differential_point.hpp>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace dp::render {

// n_m(U, V; rho) as above, unit length, double precision, and arcsin(x) / x
// for x in [-1, 1] (clamped), with its series near 0: the DP's normal model
// lives with the DP (differential_point.hpp), which the builder's shading
// error measures too.
using dp::arcsin_ratio;
using dp::map_normal;

struct NormalMapParams {
  int count = 256; // layers (rho values), >= 2
  int size = 32;   // texels per side of the finest level, >= 2
  double epsilon = 0.1;
};

// Half-extent a of the U axis for a sampling epsilon in (0, 1].
double map_u_extent(double epsilon);

// rho of layer l.
double layer_rho(int layer, int count);

// The texture coordinate (s, t) in [0, 1]^2 of map-space (U, V) in the layer with rho_l.
glm::dvec2 map_coordinate(double U, double V, double rho_layer, double u_extent);

// All layers, finest level only, as 16-bit RGBA texels 65535 (n + 1) / 2 with
// alpha 65535: count * size * size * 4 values, layer-major, then rows (t), then
// texels (s). 16 bits, not the paper's 8: 8-bit normals alone cost about 9 dB
// of PSNR against the closed form on a sphere (52 against 61 dB).
std::vector<std::uint16_t> make_normal_maps(const NormalMapParams& params);

} // namespace dp::render
