// STL reader, binary and ASCII; identical vertices welded.

#include <dp/mesh_io.hpp>
#include <dp/text_scan.hpp>

#include <cstring>
#include <unordered_map>

namespace dp {
namespace {

struct Welder {
  PointSet set;
  std::unordered_map<std::string, std::uint32_t> index;
  std::uint32_t add(const glm::dvec3& p) {
    std::string key(reinterpret_cast<const char*>(&p), sizeof p);
    const auto [it, fresh] = index.try_emplace(key, static_cast<std::uint32_t>(set.positions.size()));
    if (fresh) set.positions.push_back(p);
    return it->second;
  }
  void add_triangle(const glm::dvec3 (&v)[3]) {
    const std::uint32_t a = add(v[0]), b = add(v[1]), c = add(v[2]);
    if (a != b && b != c && a != c) set.triangles.push_back({a, b, c});
  }
};

float load_f32(const char* p) {
  std::uint32_t u = 0;
  for (int i = 3; i >= 0; --i) u = (u << 8) | static_cast<unsigned char>(p[i]);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

Result<PointSet> parse_binary(std::string_view bytes, std::uint32_t count, std::string_view source) {
  Welder w;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::size_t at = 84 + 50 * static_cast<std::size_t>(i);
    glm::dvec3 v[3];
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) {
        const float f = load_f32(bytes.data() + at + 12 + 12 * k + 4 * c);
        if (!std::isfinite(f)) return text::byte_error(ErrorCode::non_finite, source, at + 12 + 12 * k + 4 * c, "vertex coordinate is not finite");
        v[k][c] = f;
      }
    w.add_triangle(v);
  }
  return std::move(w.set);
}

// One keyword line of an ASCII facet; returns what is wrong or "".
std::string expect(text::LineReader& lines, std::vector<std::string_view>& t, std::string_view word) {
  if (!lines.next_nonempty(t, 0)) return "file ends where '" + std::string(word) + "' was expected";
  if (t[0] != word) return "expected '" + std::string(word) + "', got '" + std::string(t[0]) + "'";
  return {};
}

Result<PointSet> parse_ascii(std::string_view text, std::string_view source) {
  text::LineReader lines(text);
  std::vector<std::string_view> t;
  if (!lines.next_nonempty(t, 0) || t[0] != "solid") return make_error(ErrorCode::bad_magic, std::string(source) + ": not an STL file");
  Welder w;
  for (;;) {
    if (!lines.next_nonempty(t, 0)) return text::line_error(source, lines.line(), "file ends without endsolid");
    if (t[0] == "endsolid") break;
    if (t[0] != "facet") return text::line_error(source, lines.line(), "expected 'facet' or 'endsolid', got '" + std::string(t[0]) + "'");
    if (std::string what = expect(lines, t, "outer"); !what.empty()) return text::line_error(source, lines.line(), what);
    glm::dvec3 v[3];
    for (auto& p : v) {
      if (std::string what = expect(lines, t, "vertex"); !what.empty()) return text::line_error(source, lines.line(), what);
      if (t.size() != 4 || !text::parse_finite(t[1], p.x) || !text::parse_finite(t[2], p.y) || !text::parse_finite(t[3], p.z))
        return text::line_error(source, lines.line(), "expected 'vertex x y z' with finite numbers");
    }
    for (std::string_view word : {"endloop", "endfacet"})
      if (std::string what = expect(lines, t, word); !what.empty()) return text::line_error(source, lines.line(), what);
    w.add_triangle(v);
  }
  return std::move(w.set);
}

} // namespace

Result<PointSet> parse_stl(std::string_view bytes, std::string_view source) {
  if (bytes.size() >= 84) {
    std::uint32_t n = 0;
    for (int i = 3; i >= 0; --i) n = (n << 8) | static_cast<unsigned char>(bytes[80 + static_cast<std::size_t>(i)]);
    if ((bytes.size() - 84) % 50 == 0 && (bytes.size() - 84) / 50 == n) return parse_binary(bytes, n, source);
  }
  if (bytes.substr(0, 5) == "solid") return parse_ascii(bytes, source);
  return make_error(ErrorCode::truncated, std::string(source) + ": neither ASCII STL (no 'solid') nor binary STL (size " +
                                              std::to_string(bytes.size()) + " is not 84 + 50 * the triangle count)");
}

} // namespace dp
