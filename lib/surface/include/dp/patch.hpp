// Tensor-product surface patches: Bezier (any degree) and rational B-splines
// (NURBS, arbitrary clamped or unclamped knot vectors and weights), evaluated
// exactly with first and second partial derivatives.
//
// One representation serves both: a Bezier patch of degree (p,q) is a
// B-spline patch with knots {0 x (p+1), 1 x (p+1)}, so there is one evaluator.
#pragma once

#include <dp/error.hpp>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace dp {

struct Patch {
  int degree_u = 0, degree_v = 0;
  int count_u = 0, count_v = 0;        // control points along u and v
  std::vector<double> knots_u;         // count_u + degree_u + 1 values, non-decreasing
  std::vector<double> knots_v;         // count_v + degree_v + 1 values
  // Homogeneous control points (w*x, w*y, w*z, w), index i * count_v + j with
  // i along u and j along v. For a non-rational patch every w is 1.
  std::vector<glm::dvec4> control;
  bool rational = false;
  // Parameter domain sampled and evaluated: a sub-rectangle of the knot span
  // [knots[degree], knots[count]] in each direction.
  double u0 = 0, u1 = 1, v0 = 0, v1 = 1;
};

// Position and partial derivatives at one (u,v), in model units.
struct SurfaceDerivatives {
  glm::dvec3 p, pu, pv, puu, puv, pvv;
};

// A Bezier patch of degree (degree_u, degree_v) on [0,1]^2. `points` holds
// (degree_u+1)*(degree_v+1) points, index i*(degree_v+1)+j, i along u (the
// .bpt layout). `weights` is empty (non-rational) or one positive weight per point.
Result<Patch> make_bezier_patch(int degree_u, int degree_v, std::span<const glm::dvec3> points,
                                std::span<const double> weights = {});

// A B-spline patch; points and weights laid out as for make_bezier_patch with
// count_u x count_v points. Knot vectors must be non-decreasing with
// count + degree + 1 entries and a non-empty valid span. The domain defaults
// to the full valid range [knots[degree], knots[count]].
Result<Patch> make_bspline_patch(int degree_u, int degree_v, int count_u, int count_v,
                                 std::vector<double> knots_u, std::vector<double> knots_v,
                                 std::span<const glm::dvec3> points,
                                 std::span<const double> weights = {});

// Checks every invariant of a Patch (sizes, knot order, finite values,
// positive weights, domain inside the valid knot range). Named error otherwise.
Status validate_patch(const Patch& patch);

// Exact evaluation at (u,v); (u,v) is clamped to the patch domain.
SurfaceDerivatives evaluate(const Patch& patch, double u, double v);

// Evaluates on the tensor grid us x vs; out[i * vs.size() + j] is at (us[i], vs[j]).
// Basis functions are tabulated per row and column, so this is much faster than
// calling evaluate() per point. out.size() must be us.size() * vs.size().
void evaluate_grid(const Patch& patch, std::span<const double> us, std::span<const double> vs,
                   std::span<SurfaceDerivatives> out);

// evaluate_grid for position and first derivatives only (p, pu, pv, bit for
// bit what evaluate_grid gives; puu, puv and pvv are not computed and hold
// meaningless values), for
// callers that need a point and its normal: about half the work.
void evaluate_grid_first(const Patch& patch, std::span<const double> us, std::span<const double> vs,
                         std::span<SurfaceDerivatives> out);

// A model: a named list of patches, in file order.
struct Model {
  std::string name;
  std::vector<Patch> patches;
};

} // namespace dp
