// frame_from_derivatives and principal_frame (geometry.cpp) and sampling's
// float32 rounding, restated over lanes. Every expression keeps the scalar
// code's operands and order (glm's dot is (x + y) + z, its cross
// (a.y b.z - b.y a.z, a.z b.x - b.z a.x, a.x b.y - b.x a.y), normalize
// multiplies by 1 / sqrt), so a lane's result is the scalar one bit for bit;
// branches become selects, and the checks that make the scalar code refuse a
// point become NaN in `check`: a sum of values minus itself is 0 when the sum
// is finite and NaN when it is not, which it is whenever one of the values is
// not finite (and, rarely, when finite values overflow the sum: such a point
// takes the scalar path, which gives the same result).
#include "frame_lanes.hpp"

#include <limits>

namespace dp::detail {
namespace {

constexpr std::size_t L = k_lanes;
constexpr double k_nan = std::numeric_limits<double>::quiet_NaN();

double dot3(double ax, double ay, double az, double bx, double by, double bz) { return ax * bx + ay * by + az * bz; }

} // namespace

__attribute__((target_clones("avx2", "default"))) void frame_lanes(const DerivativeLanes& __restrict d,
                                                                 FrameLanes& __restrict f) {
  // The frame in double, then its float32 rounding in a second loop: one loop
  // mixing both would run four lanes at a time and spill registers.
  double normal[3][L], dir_u[3][L], dir_v[3][L], k_u[L], k_v[L], sum[L], singular[L];
  for (std::size_t l = 0; l < L; ++l) {
    const double px = d.p[0][l], py = d.p[1][l], pz = d.p[2][l];
    const double ux = d.pu[0][l], uy = d.pu[1][l], uz = d.pu[2][l];
    const double vx = d.pv[0][l], vy = d.pv[1][l], vz = d.pv[2][l];
    const double uux = d.puu[0][l], uuy = d.puu[1][l], uuz = d.puu[2][l];
    const double uvx = d.puv[0][l], uvy = d.puv[1][l], uvz = d.puv[2][l];
    const double vvx = d.pvv[0][l], vvy = d.pvv[1][l], vvz = d.pvv[2][l];
    // Normal: pu x pv over its length; singular where the length is tiny.
    const double cx = uy * vz - vy * uz, cy = uz * vx - vz * ux, cz = ux * vy - vx * uy;
    const double len = std::sqrt(dot3(cx, cy, cz, cx, cy, cz));
    const double uu = dot3(ux, uy, uz, ux, uy, uz), vv = dot3(vx, vy, vz, vx, vy, vz);
    singular[l] = len > k_singular_ratio * (uu + vv) ? 0.0 : k_nan;
    f.volume[l] = dot3(px, py, pz, cx, cy, cz);
    const double ns = 1.0 / len;
    const double nx = cx * ns, ny = cy * ns, nz = cz * ns;
    // Tangent basis: e1 along the longer partial projected into the tangent plane, e2 = n x e1.
    const bool u_longer = uu >= vv;
    const double tx = u_longer ? ux : vx, ty = u_longer ? uy : vy, tz = u_longer ? uz : vz;
    const double tn = dot3(tx, ty, tz, nx, ny, nz);
    double e1x = tx - tn * nx, e1y = ty - tn * ny, e1z = tz - tn * nz;
    const double e1s = 1.0 / std::sqrt(dot3(e1x, e1y, e1z, e1x, e1y, e1z));
    e1x *= e1s, e1y *= e1s, e1z *= e1s;
    const double e2x = ny * e1z - e1y * nz, e2y = nz * e1x - e1z * nx, e2z = nx * e1y - e1x * ny;
    // Shape operator S = A^-T B A^-1 in (e1, e2), A the Jacobian, B the second fundamental form.
    const double a11 = dot3(ux, uy, uz, e1x, e1y, e1z), a21 = dot3(ux, uy, uz, e2x, e2y, e2z);
    const double a12 = dot3(vx, vy, vz, e1x, e1y, e1z), a22 = dot3(vx, vy, vz, e2x, e2y, e2z);
    const double inv_det = 1.0 / (a11 * a22 - a12 * a21);
    const double fl = dot3(uux, uuy, uuz, nx, ny, nz), fm = dot3(uvx, uvy, uvz, nx, ny, nz);
    const double fn = dot3(vvx, vvy, vvz, nx, ny, nz);
    const double i11 = a22 * inv_det, i12 = -a12 * inv_det, i21 = -a21 * inv_det, i22 = a11 * inv_det;
    const double t11 = fl * i11 + fm * i21, t12 = fl * i12 + fm * i22;
    const double t21 = fm * i11 + fn * i21, t22 = fm * i12 + fn * i22;
    const double s11 = i11 * t11 + i21 * t21, s12 = i11 * t12 + i21 * t22, s22 = i12 * t12 + i22 * t22;
    // Closed-form eigen-decomposition (geometry.cpp's principal_frame). scale
    // takes plain maxima where the scalar code has fmax: they differ only on
    // NaN, and a NaN there makes k1 NaN, so the lane is refused either way.
    const double mean = 0.5 * (s11 + s22), half_diff = 0.5 * (s11 - s22);
    const double radius = std::sqrt(half_diff * half_diff + s12 * s12);
    const double a_s11 = std::fabs(s11), a_s22 = std::fabs(s22), a_s12 = std::fabs(s12);
    const double scale_12 = a_s11 > a_s22 ? a_s11 : a_s22;
    const double scale = scale_12 > a_s12 ? scale_12 : a_s12;
    const bool distinct = radius > k_umbilic_ratio * scale;
    const double x = half_diff >= 0.0 ? radius + half_diff : s12;
    const double y = half_diff >= 0.0 ? s12 : radius - half_diff;
    const double xy = 1.0 / std::sqrt(x * x + y * y);
    const double c = distinct ? x * xy : 1.0, s = distinct ? y * xy : 0.0;
    const double k1 = mean + radius, k2 = mean - radius;
    const double d1x = c * e1x + s * e2x, d1y = c * e1y + s * e2y, d1z = c * e1z + s * e2z;
    const double d2x = -s * e1x + c * e2x, d2y = -s * e1y + c * e2y, d2z = -s * e1z + c * e2z;
    // |k_u| >= |k_v|, the frame kept right-handed.
    const bool swap = std::fabs(k2) > std::fabs(k1);
    k_u[l] = swap ? k2 : k1, k_v[l] = swap ? k1 : k2;
    dir_u[0][l] = swap ? d2x : d1x, dir_u[1][l] = swap ? d2y : d1y, dir_u[2][l] = swap ? d2z : d1z;
    dir_v[0][l] = swap ? -d1x : d2x, dir_v[1][l] = swap ? -d1y : d2y, dir_v[2][l] = swap ? -d1z : d2z;
    normal[0][l] = nx, normal[1][l] = ny, normal[2][l] = nz;
    // One float32 store here makes the vectoriser take eight lanes per
    // iteration (two interleaved registers of doubles under AVX2), which hides
    // the latency of the chain of square roots and divisions (5% in a same-run A/B).
    f.position[0][l] = float(px), f.position[1][l] = float(py), f.position[2][l] = float(pz);
    // What frame_from_derivatives checks: every input, then every output.
    sum[l] = px + py + pz + ux + uy + uz + vx + vy + vz + uux + uuy + uuz + uvx + uvy + uvz + vvx + vvy + vvz + nx +
             ny + nz + dir_u[0][l] + dir_u[1][l] + dir_u[2][l] + dir_v[0][l] + dir_v[1][l] + dir_v[2][l] + k_u[l] +
             k_v[l];
  }
  // The other float32 fields; a value past float32's range turns infinite
  // (unit vectors cannot, so only the position and curvatures are checked).
  // One plain loop per array, so each vectorises.
  for (std::size_t c = 0; c < 3; ++c) {
    for (std::size_t l = 0; l < L; ++l) f.normal[c][l] = float(normal[c][l]);
    for (std::size_t l = 0; l < L; ++l) f.dir_u[c][l] = float(dir_u[c][l]);
    for (std::size_t l = 0; l < L; ++l) f.dir_v[c][l] = float(dir_v[c][l]);
  }
  for (std::size_t l = 0; l < L; ++l) {
    const float ku = float(k_u[l]), kv = float(k_v[l]);
    f.k_u[l] = ku;
    f.k_v[l] = ordered_k_v(ku, kv);
    const float fsum = f.position[0][l] + f.position[1][l] + f.position[2][l] + ku + kv;
    f.check[l] = (sum[l] - sum[l]) + singular[l] + double(fsum - fsum);
  }
}

} // namespace dp::detail
