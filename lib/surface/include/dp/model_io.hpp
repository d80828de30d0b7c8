// Reading models: the .bpt Bezier patch format, OBJ free-form surfaces
// (cstype [rat] bezier | bspline), and the models compiled into the library.
//
// Every parse error is one line naming the source, the line number and what
// is wrong ("teapot.bpt:17: expected 3 numbers for a control point, got 2");
// a model is returned whole or not at all.
#pragma once

#include <dp/error.hpp>
#include <dp/patch.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace dp {

// .bpt: patch count, then per patch "n m" and (n+1)(m+1) points "x y z",
// point k = P[k / (m+1)][k % (m+1)] with the first index along u.
// `source` names the input in error messages.
Result<Model> parse_bpt(std::string_view text, std::string_view source);

// OBJ free-form surfaces. Supported statements: v (x y z [w]), cstype [rat]
// bezier|bspline, deg, surf s0 s1 t0 t1 v1[/vt/vn] ..., parm u|v ..., end;
// comments and other statements (vt, vn, f, g, o, s, usemtl, ...) are ignored.
// Control vertices are listed u fastest (OBJ spec); for rational surfaces the
// w of each v statement is its weight and x y z are Cartesian. Negative vertex
// indices count back from the last v. For Bezier, parm u lists the segment
// breakpoints and the control count is segments * degree + 1.
Result<Model> parse_obj(std::string_view text, std::string_view source);

// A built-in model by name ("teapot", "sphere8", "geomdl_surface01").
Result<Model> builtin_model(std::string_view name);
std::vector<std::string> builtin_model_names();

// A built-in name, or a path to a .bpt or .obj file (chosen by extension).
Result<Model> load_model(const std::string& name_or_path);

} // namespace dp
