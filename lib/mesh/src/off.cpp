// OFF reader: header, counts, vertex lines, face lines.
#include "fan.hpp"

#include <dp/mesh_io.hpp>
#include <dp/text_scan.hpp>

namespace dp {
namespace {

using text::line_error;

bool read_point(const std::vector<std::string_view>& t, std::size_t first, glm::dvec3& p) {
  return t.size() >= first + 3 && text::parse_finite(t[first], p.x) && text::parse_finite(t[first + 1], p.y) &&
         text::parse_finite(t[first + 2], p.z);
}

// "n i1 .. in [colour]" into the set.
std::string read_face(const std::vector<std::string_view>& t, PointSet& set, std::vector<std::int64_t>& idx) {
  std::uint64_t n = 0;
  if (!text::parse_count(t[0], n)) return "expected a vertex count first on a face line";
  if (n > t.size() - 1) return "face promises " + std::to_string(n) + " indices, the line has " + std::to_string(t.size() - 1);
  idx.clear();
  for (std::size_t k = 1; k <= n; ++k) {
    std::uint64_t i = 0;
    if (!text::parse_count(t[k], i)) return "'" + std::string(t[k]) + "' is not a vertex index";
    idx.push_back(i > 0xFFFFFFFFull ? -1 : static_cast<std::int64_t>(i));
  }
  return mesh_detail::add_polygon(set, idx);
}

} // namespace

Result<PointSet> parse_off(std::string_view text, std::string_view source) {
  text::LineReader lines(text);
  std::vector<std::string_view> t;
  if (!lines.next_nonempty(t) || (t[0] != "OFF" && t[0] != "NOFF" && t[0] != "COFF"))
    return make_error(ErrorCode::bad_magic, std::string(source) + ": not an OFF file (no OFF line)");
  const bool has_normals = t[0] == "NOFF";
  std::vector<std::string_view> counts(t.begin() + 1, t.end());
  if (counts.empty() && lines.next_nonempty(t)) counts = t;
  std::uint64_t nv = 0, nf = 0;
  if (counts.size() < 2 || !text::parse_count(counts[0], nv) || !text::parse_count(counts[1], nf))
    return line_error(source, lines.line(), "expected 'vertex_count face_count edge_count'");
  if (nv + nf > lines.bytes_left() / 2 || nv > 0xFFFFFFFFull)
    return line_error(source, lines.line(), "counts " + std::to_string(nv) + " and " + std::to_string(nf) + " exceed what the file can hold");
  PointSet set;
  set.positions.reserve(nv);
  for (std::uint64_t i = 0; i < nv; ++i) {
    glm::dvec3 p, n{0.0};
    if (!lines.next_nonempty(t)) return line_error(source, lines.line(), "file ends after " + std::to_string(i) + " vertices");
    if (!read_point(t, 0, p) || (has_normals && !read_point(t, 3, n)))
      return line_error(source, lines.line(), has_normals ? "expected 6 finite numbers for a vertex" : "expected 3 finite numbers for a vertex");
    set.positions.push_back(p);
    if (has_normals) set.normals.push_back(n);
  }
  std::vector<std::int64_t> idx;
  for (std::uint64_t f = 0; f < nf; ++f) {
    if (!lines.next_nonempty(t)) return line_error(source, lines.line(), "file ends after " + std::to_string(f) + " faces");
    if (std::string what = read_face(t, set, idx); !what.empty()) return line_error(source, lines.line(), what);
  }
  return set;
}

} // namespace dp
