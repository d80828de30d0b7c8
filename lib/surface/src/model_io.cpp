#include <dp/model_io.hpp>

#include "builtin_models_data.hpp"

#include <dp/text_scan.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace dp {
namespace {

using text::NumberStatus;
using text::TextLine;

Error parse_error(std::string_view source, int line, const std::string& what) { return text::line_error(source, line, what); }

Error non_finite_error(std::string_view source, int line, const std::string& what) {
  return make_error(ErrorCode::non_finite, std::string(source) + ":" + std::to_string(line) + ": " + what);
}

// Parses tokens[first, first+count) as finite numbers into out.
Status parse_numbers(std::string_view source, const TextLine& line, std::size_t first, std::size_t count,
                     double* out, const std::string& what) {
  for (std::size_t k = 0; k < count; ++k) {
    std::string_view tok = line.tokens[first + k];
    switch (text::parse_number(tok, out[k])) {
    case NumberStatus::ok: break;
    case NumberStatus::not_finite:
      return non_finite_error(source, line.number, what + ": '" + std::string(tok) + "' is not a finite number");
    case NumberStatus::not_a_number:
      return parse_error(source, line.number, what + ": '" + std::string(tok) + "' is not a number");
    }
  }
  return {};
}

std::string model_name_from(std::string_view source) {
  return std::filesystem::path(std::string(source)).stem().string();
}

} // namespace

Result<Model> parse_bpt(std::string_view text, std::string_view source) {
  const std::vector<TextLine> lines = text::split_lines(text, false);
  Model model;
  model.name = model_name_from(source);
  std::size_t li = 0;
  const int last_line = lines.empty() ? 1 : lines.back().number;
  if (lines.empty()) return parse_error(source, 1, "empty file: expected the number of patches");
  long long patch_count = 0;
  if (lines[0].tokens.size() != 1 || !text::parse_int(lines[0].tokens[0], patch_count))
    return parse_error(source, lines[0].number, "expected the number of patches (one integer)");
  if (patch_count < 1 || patch_count > 1000000)
    return parse_error(source, lines[0].number,
                       "patch count must be 1..1000000, got " + std::to_string(patch_count));
  ++li;
  for (long long p = 0; p < patch_count; ++p) {
    const std::string patch_name = "patch " + std::to_string(p);
    if (li >= lines.size())
      return parse_error(source, last_line,
                         "unexpected end of file: expected " + std::to_string(patch_count) +
                             " patches, found " + std::to_string(p));
    const TextLine& head = lines[li++];
    long long n = 0, m = 0;
    if (head.tokens.size() != 2 || !text::parse_int(head.tokens[0], n) || !text::parse_int(head.tokens[1], m))
      return parse_error(source, head.number, patch_name + ": expected the degrees 'n m' (two integers)");
    if (n < 1 || m < 1 || n > 31 || m > 31)
      return parse_error(source, head.number, patch_name + ": degrees must be 1..31, got " +
                                                  std::to_string(n) + " " + std::to_string(m));
    const std::size_t count = std::size_t((n + 1) * (m + 1));
    std::vector<glm::dvec3> points(count);
    for (std::size_t k = 0; k < count; ++k) {
      if (li >= lines.size())
        return parse_error(source, last_line,
                           "unexpected end of file: " + patch_name + " needs " + std::to_string(count) +
                               " control points, found " + std::to_string(k));
      const TextLine& line = lines[li++];
      const std::string what = patch_name + " control point " + std::to_string(k);
      if (line.tokens.size() != 3)
        return parse_error(source, line.number, what + ": expected 3 numbers 'x y z', found " +
                                                    std::to_string(line.tokens.size()) + " tokens");
      double xyz[3];
      if (Status s = parse_numbers(source, line, 0, 3, xyz, what); !s) return s.error();
      points[k] = glm::dvec3(xyz[0], xyz[1], xyz[2]);
    }
    Result<Patch> patch = make_bezier_patch(int(n), int(m), points);
    if (!patch) return parse_error(source, head.number, patch_name + ": " + patch.error().message);
    model.patches.push_back(std::move(patch).value());
  }
  if (li < lines.size())
    return parse_error(source, lines[li].number,
                       "unexpected content after the last of " + std::to_string(patch_count) + " patches");
  return model;
}

namespace {

struct ObjSurface {
  int line = 0;
  double s0 = 0, s1 = 0, t0 = 0, t1 = 0;
  std::vector<long long> refs; // as written (1-based or negative)
  std::vector<double> parm_u, parm_v;
  int parm_u_line = 0, parm_v_line = 0;
};

struct ObjState {
  bool have_cstype = false, rational = false, bspline = false;
  int deg_u = -1, deg_v = -1;
};

// Bezier breakpoints b0 < b1 < ... < bk -> clamped knot vector with interior multiplicity deg.
std::vector<double> bezier_knots_from_breakpoints(const std::vector<double>& b, int deg) {
  std::vector<double> knots;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const int mult = (i == 0 || i + 1 == b.size()) ? deg + 1 : deg;
    knots.insert(knots.end(), std::size_t(mult), b[i]);
  }
  return knots;
}

Result<Patch> finish_obj_surface(std::string_view source, const ObjState& state, const ObjSurface& surf,
                                 const std::vector<glm::dvec4>& vertices, int end_line) {
  if (!state.have_cstype) return parse_error(source, surf.line, "surf without a preceding cstype");
  if (state.deg_u < 1 || state.deg_v < 1)
    return parse_error(source, surf.line, "surf needs 'deg du dv' with both degrees >= 1");
  if (state.deg_u > 31 || state.deg_v > 31) return parse_error(source, surf.line, "degrees must be <= 31");
  if (surf.parm_u.size() < 2) return parse_error(source, end_line, "surface needs 'parm u' with at least 2 values");
  if (surf.parm_v.size() < 2) return parse_error(source, end_line, "surface needs 'parm v' with at least 2 values");
  std::vector<double> knots_u, knots_v;
  int count_u, count_v;
  if (state.bspline) {
    knots_u = surf.parm_u;
    knots_v = surf.parm_v;
    count_u = int(knots_u.size()) - state.deg_u - 1;
    count_v = int(knots_v.size()) - state.deg_v - 1;
    if (count_u < state.deg_u + 1 || count_v < state.deg_v + 1)
      return parse_error(source, end_line, "bspline knot vectors too short for the degree");
  } else {
    for (std::size_t i = 1; i < surf.parm_u.size(); ++i)
      if (!(surf.parm_u[i] > surf.parm_u[i - 1]))
        return parse_error(source, surf.parm_u_line, "Bezier breakpoints in 'parm u' must increase");
    for (std::size_t i = 1; i < surf.parm_v.size(); ++i)
      if (!(surf.parm_v[i] > surf.parm_v[i - 1]))
        return parse_error(source, surf.parm_v_line, "Bezier breakpoints in 'parm v' must increase");
    knots_u = bezier_knots_from_breakpoints(surf.parm_u, state.deg_u);
    knots_v = bezier_knots_from_breakpoints(surf.parm_v, state.deg_v);
    count_u = int(surf.parm_u.size() - 1) * state.deg_u + 1;
    count_v = int(surf.parm_v.size() - 1) * state.deg_v + 1;
  }
  const std::size_t expected = std::size_t(count_u) * std::size_t(count_v);
  if (surf.refs.size() != expected)
    return parse_error(source, surf.line,
                       "surf lists " + std::to_string(surf.refs.size()) + " control vertices, the degrees and parm "
                       "values need " + std::to_string(count_u) + " x " + std::to_string(count_v) + " = " +
                           std::to_string(expected));
  std::vector<glm::dvec3> points(expected);
  std::vector<double> weights(expected);
  const long long nv = (long long)vertices.size();
  for (int j = 0; j < count_v; ++j)
    for (int i = 0; i < count_u; ++i) {
      const long long ref = surf.refs[std::size_t(i + j * count_u)]; // OBJ: u varies fastest
      const long long idx = ref > 0 ? ref - 1 : nv + ref;
      if (ref == 0 || idx < 0 || idx >= nv)
        return parse_error(source, surf.line, "control vertex index " + std::to_string(ref) + " is out of range (" +
                                                  std::to_string(nv) + " vertices defined)");
      const glm::dvec4& v = vertices[std::size_t(idx)];
      const std::size_t k = std::size_t(i) * std::size_t(count_v) + std::size_t(j);
      points[k] = glm::dvec3(v);
      weights[k] = state.rational ? v.w : 1.0;
    }
  Result<Patch> patch = make_bspline_patch(state.deg_u, state.deg_v, count_u, count_v, knots_u, knots_v, points,
                                           weights);
  if (!patch) return parse_error(source, surf.line, patch.error().message);
  Patch out = std::move(patch).value();
  out.u0 = surf.s0;
  out.u1 = surf.s1;
  out.v0 = surf.t0;
  out.v1 = surf.t1;
  if (Status s = validate_patch(out); !s)
    return parse_error(source, surf.line, "surf range " + std::to_string(surf.s0) + " " + std::to_string(surf.s1) +
                                              " " + std::to_string(surf.t0) + " " + std::to_string(surf.t1) +
                                              ": " + s.error().message);
  return out;
}

} // namespace

Result<Model> parse_obj(std::string_view text, std::string_view source) {
  const std::vector<TextLine> lines = text::split_lines(text, true);
  Model model;
  model.name = model_name_from(source);
  std::vector<glm::dvec4> vertices;
  ObjState state;
  bool in_surface = false;
  ObjSurface surf;
  for (const TextLine& line : lines) {
    const std::string_view key = line.tokens[0];
    const std::size_t args = line.tokens.size() - 1;
    if (key == "v") {
      if (args != 3 && args != 4)
        return parse_error(source, line.number, "'v' needs 3 or 4 numbers, found " + std::to_string(args));
      double c[4] = {0, 0, 0, 1};
      if (Status s = parse_numbers(source, line, 1, args, c, "vertex"); !s) return s.error();
      if (args == 4 && !(c[3] > 0.0))
        return parse_error(source, line.number, "vertex weight must be positive, got " + std::string(line.tokens[4]));
      vertices.emplace_back(c[0], c[1], c[2], c[3]);
    } else if (key == "cstype") {
      std::size_t k = 1;
      state.rational = false;
      if (args >= 1 && line.tokens[1] == "rat") state.rational = true, ++k;
      if (k != line.tokens.size() - 1) return parse_error(source, line.number, "expected 'cstype [rat] TYPE'");
      const std::string_view type = line.tokens[k];
      if (type == "bezier") state.bspline = false;
      else if (type == "bspline") state.bspline = true;
      else
        return parse_error(source, line.number, "unsupported cstype '" + std::string(type) +
                                                    "' (supported: bezier, bspline, optionally rat)");
      state.have_cstype = true;
    } else if (key == "deg") {
      long long du = 0, dv = 0;
      if (args != 2 || !text::parse_int(line.tokens[1], du) || !text::parse_int(line.tokens[2], dv))
        return parse_error(source, line.number, "expected 'deg du dv' with two integers (surfaces only)");
      if (du < 1 || dv < 1 || du > 31 || dv > 31)
        return parse_error(source, line.number, "degrees must be 1..31");
      state.deg_u = int(du);
      state.deg_v = int(dv);
    } else if (key == "surf") {
      if (in_surface) return parse_error(source, line.number, "'surf' inside another surface (missing 'end')");
      if (args < 5) return parse_error(source, line.number, "expected 'surf s0 s1 t0 t1 v1 v2 ...'");
      surf = ObjSurface{};
      surf.line = line.number;
      double r[4];
      if (Status s = parse_numbers(source, line, 1, 4, r, "surf range"); !s) return s.error();
      surf.s0 = r[0], surf.s1 = r[1], surf.t0 = r[2], surf.t1 = r[3];
      for (std::size_t k = 5; k < line.tokens.size(); ++k) {
        std::string_view tok = line.tokens[k];
        tok = tok.substr(0, tok.find('/'));
        long long ref = 0;
        if (!text::parse_int(tok, ref))
          return parse_error(source, line.number, "control vertex '" + std::string(line.tokens[k]) +
                                                      "' is not a vertex index");
        surf.refs.push_back(ref);
      }
      in_surface = true;
    } else if (key == "parm") {
      if (!in_surface) return parse_error(source, line.number, "'parm' outside a surf ... end block");
      if (args < 3 || (line.tokens[1] != "u" && line.tokens[1] != "v"))
        return parse_error(source, line.number, "expected 'parm u|v p1 p2 ...' with at least two values");
      std::vector<double> values(args - 1);
      if (Status s = parse_numbers(source, line, 2, args - 1, values.data(), "parm value"); !s) return s.error();
      for (std::size_t k = 1; k < values.size(); ++k)
        if (values[k] < values[k - 1]) return parse_error(source, line.number, "parm values must not decrease");
      if (line.tokens[1] == "u") surf.parm_u = std::move(values), surf.parm_u_line = line.number;
      else surf.parm_v = std::move(values), surf.parm_v_line = line.number;
    } else if (key == "end") {
      if (!in_surface) return parse_error(source, line.number, "'end' without a surf");
      Result<Patch> patch = finish_obj_surface(source, state, surf, vertices, line.number);
      if (!patch) return patch.error();
      model.patches.push_back(std::move(patch).value());
      in_surface = false;
    } else if (key == "curv" || key == "curv2" || key == "bmat" || key == "step") {
      return parse_error(source, line.number, "'" + std::string(key) + "' is not supported (surfaces only)");
    }
    // Other statements (vt, vn, vp, f, l, p, g, o, s, mg, usemtl, mtllib, trim,
    // hole, scrv, sp, con, ctech, stech, ...) do not change the surface shape.
  }
  if (in_surface)
    return parse_error(source, lines.empty() ? 1 : lines.back().number,
                       "unexpected end of file inside the surf started on line " + std::to_string(surf.line));
  if (model.patches.empty())
    return parse_error(source, lines.empty() ? 1 : lines.back().number, "no free-form surfaces (surf ... end) found");
  return model;
}

std::vector<std::string> builtin_model_names() {
  std::vector<std::string> names;
  for (int i = 0; i < detail::k_builtin_model_count; ++i) names.emplace_back(detail::k_builtin_models[i].name);
  return names;
}

Result<Model> builtin_model(std::string_view name) {
  for (int i = 0; i < detail::k_builtin_model_count; ++i) {
    const auto& m = detail::k_builtin_models[i];
    if (name == m.name) {
      Result<Model> model = parse_bpt(m.text, m.file);
      if (model) model.value().name = m.name;
      return model;
    }
  }
  std::string known;
  for (const std::string& n : builtin_model_names()) known += (known.empty() ? "" : ", ") + n;
  return make_error(ErrorCode::invalid_argument, "unknown built-in model '" + std::string(name) + "' (built in: " +
                                                     known + ")");
}

Result<Model> load_model(const std::string& name_or_path) {
  for (const std::string& n : builtin_model_names())
    if (n == name_or_path) return builtin_model(name_or_path);
  const std::filesystem::path path(name_or_path);
  const std::string ext = path.extension().string();
  if (ext != ".bpt" && ext != ".obj") {
    std::string known;
    for (const std::string& n : builtin_model_names()) known += (known.empty() ? "" : ", ") + n;
    return make_error(ErrorCode::invalid_argument, "'" + name_or_path +
                                                       "' is neither a built-in model (" + known +
                                                       ") nor a .bpt or .obj file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::io, name_or_path + ": cannot open for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return make_error(ErrorCode::io, name_or_path + ": read failed");
  const std::string text = buffer.str();
  return ext == ".bpt" ? parse_bpt(text, name_or_path) : parse_obj(text, name_or_path);
}

} // namespace dp
