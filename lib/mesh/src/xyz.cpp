// XYZ reader: "x y z" or "x y z nx ny nz" per line.

#include <dp/mesh_io.hpp>
#include <dp/text_scan.hpp>

namespace dp {

Result<PointSet> parse_xyz(std::string_view text, std::string_view source) {
  text::LineReader lines(text);
  std::vector<std::string_view> t;
  PointSet set;
  std::size_t columns = 0;
  while (lines.next_nonempty(t)) {
    if (columns == 0) {
      if (t.size() != 3 && t.size() != 6)
        return text::line_error(source, lines.line(), "expected 3 or 6 numbers, got " + std::to_string(t.size()));
      columns = t.size();
    } else if (t.size() != columns) {
      return text::line_error(source, lines.line(), "expected " + std::to_string(columns) + " numbers like the first line, got " + std::to_string(t.size()));
    }
    double v[6] = {};
    for (std::size_t i = 0; i < columns; ++i)
      if (!text::parse_finite(t[i], v[i]))
        return text::line_error(source, lines.line(), "'" + std::string(t[i]) + "' is not a finite number");
    set.positions.push_back({v[0], v[1], v[2]});
    if (columns == 6) set.normals.push_back({v[3], v[4], v[5]});
  }
  if (set.positions.empty()) return make_error(ErrorCode::parse, std::string(source) + ": no points");
  return set;
}

} // namespace dp
