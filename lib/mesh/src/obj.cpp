// OBJ polygon mesh reader: v and f statements, everything else read past.
#include "fan.hpp"

#include <dp/mesh_io.hpp>
#include <dp/text_scan.hpp>

#include <cstdint>

namespace dp {
namespace {

using text::line_error;

// A face corner "v", "v/vt", "v//vn" or "v/vt/vn": the vertex index, 0-based
// (negative indices count back from the vertices read so far).
bool corner_index(std::string_view token, std::size_t vertices_so_far, std::int64_t& out) {
  long long i = 0;
  if (!text::parse_int(token.substr(0, token.find('/')), i) || i == 0) return false;
  out = i > 0 ? i - 1 : static_cast<std::int64_t>(vertices_so_far) + i;
  return true;
}

struct PendingFace {
  int line;
  std::size_t first, count; // into the flat corner list
};

} // namespace

bool obj_is_polygon_mesh(std::string_view text) {
  bool faces = false;
  for (const text::TextLine& line : text::split_lines(text, true)) {
    if (line.tokens[0] == "surf" || line.tokens[0] == "cstype") return false;
    faces = faces || line.tokens[0] == "f";
  }
  return faces;
}

Result<PointSet> parse_obj_mesh(std::string_view text, std::string_view source) {
  PointSet set;
  std::vector<std::int64_t> corners;
  std::vector<PendingFace> faces;
  for (const text::TextLine& line : text::split_lines(text, true)) {
    const std::string_view key = line.tokens[0];
    if (key == "v") {
      glm::dvec3 p;
      if (line.tokens.size() < 4 || line.tokens.size() > 5 || !text::parse_finite(line.tokens[1], p.x) ||
          !text::parse_finite(line.tokens[2], p.y) || !text::parse_finite(line.tokens[3], p.z))
        return line_error(source, line.number, "expected 'v x y z [w]' with finite numbers");
      set.positions.push_back(p);
    } else if (key == "f") {
      if (line.tokens.size() < 4)
        return line_error(source, line.number, "a face needs at least 3 vertices, got " + std::to_string(line.tokens.size() - 1));
      faces.push_back({line.number, corners.size(), line.tokens.size() - 1});
      for (std::size_t k = 1; k < line.tokens.size(); ++k) {
        std::int64_t i = 0;
        if (!corner_index(line.tokens[k], set.positions.size(), i))
          return line_error(source, line.number, "'" + std::string(line.tokens[k]) + "' is not a vertex reference");
        corners.push_back(i);
      }
    } else if (key == "cstype" || key == "surf") {
      return line_error(source, line.number, "free-form surface statement in a polygon mesh read (load it as a patch model)");
    }
  }
  // Positive indices may name vertices listed after the face: check them all at the end.
  std::vector<std::int64_t> polygon;
  for (const PendingFace& f : faces) {
    polygon.assign(corners.begin() + static_cast<std::ptrdiff_t>(f.first),
                   corners.begin() + static_cast<std::ptrdiff_t>(f.first + f.count));
    if (std::string what = mesh_detail::add_polygon(set, polygon); !what.empty()) return line_error(source, f.line, what);
  }
  if (set.positions.empty()) return make_error(ErrorCode::parse, std::string(source) + ": no vertices");
  return set;
}

} // namespace dp
