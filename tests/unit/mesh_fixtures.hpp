// Meshes and clouds sampled from analytic surfaces, with their true normals,
// principal curvatures and directions (outward normals, so k < 0 where convex).
#pragma once

#include <dp/curvature_estimate.hpp>
#include <dp/point_set.hpp>

#include <glm/geometric.hpp>

#include <cmath>
#include <random>
#include <vector>

namespace dp::test {

struct TruthSet {
  PointSet set;
  std::vector<SurfaceFrame> truth; // one per point
  double max_abs_k = 0;
};

constexpr double k_pi = 3.14159265358979323846;

// Torus around z, tube angle t, ring angle p.
inline SurfaceFrame torus_frame(double big_r, double r, double t, double p) {
  SurfaceFrame f;
  f.normal = {std::cos(t) * std::cos(p), std::cos(t) * std::sin(p), std::sin(t)};
  f.position = glm::dvec3(big_r * std::cos(p), big_r * std::sin(p), 0.0) + r * f.normal;
  f.k_u = -1.0 / r;
  f.k_v = -std::cos(t) / (big_r + r * std::cos(t));
  f.dir_u = {-std::sin(t) * std::cos(p), -std::sin(t) * std::sin(p), std::cos(t)};
  f.dir_v = glm::cross(f.normal, f.dir_u);
  return f;
}

// A torus mesh on an nt x np grid, each vertex moved in parameter space by up
// to jitter cells (staying on the surface), then optionally along its normal
// by a Gaussian of sigma normal_noise (model units).
inline TruthSet torus_mesh(int nt, int np, double jitter, double normal_noise = 0.0, unsigned seed = 1) {
  const double big_r = 1.0, r = 0.4;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::normal_distribution<double> g(0.0, 1.0);
  TruthSet ts;
  ts.max_abs_k = 1.0 / r;
  for (int i = 0; i < nt; ++i)
    for (int j = 0; j < np; ++j) {
      const double t = 2 * k_pi * (i + u(rng)) / nt, p = 2 * k_pi * (j + u(rng)) / np;
      SurfaceFrame f = torus_frame(big_r, r, t, p);
      ts.truth.push_back(f);
      ts.set.positions.push_back(f.position + (normal_noise > 0 ? normal_noise * g(rng) : 0.0) * f.normal);
    }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>(((i + nt) % nt) * np + (j + np) % np); };
  for (int i = 0; i < nt; ++i)
    for (int j = 0; j < np; ++j) {
      ts.set.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      ts.set.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  return ts;
}

// n points uniform by area on the torus, no normals, displaced along the
// normal by a Gaussian of sigma noise (model units).
inline TruthSet torus_cloud(std::size_t n, double noise, unsigned seed = 2) {
  const double big_r = 1.0, r = 0.4;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  TruthSet ts;
  ts.max_abs_k = 1.0 / r;
  while (ts.truth.size() < n) {
    const double t = 2 * k_pi * u01(rng), p = 2 * k_pi * u01(rng);
    if (u01(rng) * (big_r + r) > big_r + r * std::cos(t)) continue;
    const SurfaceFrame f = torus_frame(big_r, r, t, p);
    ts.truth.push_back(f);
    ts.set.positions.push_back(f.position + (noise > 0 ? noise * g(rng) : 0.0) * f.normal);
  }
  return ts;
}

// An icosphere of radius rad subdivided `levels` times, every vertex moved
// tangentially by up to jitter edge lengths and put back on the sphere.
TruthSet jittered_icosphere(double rad, int levels, double jitter, unsigned seed = 3);

struct ErrorFigures {
  double curvature_rms = 0;   // RMS over both principal curvatures of |est - true|, / max |k|
  double direction_mean_deg = 0; // mean angle of dir_u against the truth where |k1 - k2| > gap
  double normal_mean_deg = 0;
  std::size_t flipped = 0;    // normals facing away from the truth
};

// The figures of an estimate against the truth; directions only where the
// true |k_u - k_v| exceeds gap (1 / model units).
ErrorFigures compare(const CurvatureEstimate& est, const TruthSet& ts, double gap);

} // namespace dp::test
