// Splitting model text into numbered lines of whitespace-separated tokens,
// and strict number parsing, shared by the model parsers.
#pragma once

#include <charconv>
#include <cmath>
#include <string_view>
#include <vector>

namespace dp::detail {

struct TextLine {
  int number = 0; // 1-based
  std::vector<std::string_view> tokens;
};

// Non-empty lines with their tokens; '#' starts a comment. A line ending in
// '\' continues on the next (OBJ); the joined line keeps the first number.
inline std::vector<TextLine> split_lines(std::string_view text, bool backslash_continuation) {
  std::vector<TextLine> lines;
  int number = 0;
  bool continuing = false;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    ++number;
    pos = end + 1;
    if (std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    bool continues = false;
    if (backslash_continuation) {
      std::size_t last = line.find_last_not_of(" \t\r");
      if (last != std::string_view::npos && line[last] == '\\') {
        continues = true;
        line = line.substr(0, last);
      }
    }
    if (!continuing) lines.push_back(TextLine{number, {}});
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == '\f' ||
                                 line[i] == '\v'))
        ++i;
      std::size_t j = i;
      while (j < line.size() && !(line[j] == ' ' || line[j] == '\t' || line[j] == '\r' || line[j] == '\f' ||
                                  line[j] == '\v'))
        ++j;
      if (j > i) lines.back().tokens.push_back(line.substr(i, j - i));
      i = j;
    }
    continuing = continues;
    if (!continuing && lines.back().tokens.empty()) lines.pop_back();
    if (end == text.size()) break;
  }
  // A continuation on the last line leaves a line that may hold no token.
  if (!lines.empty() && lines.back().tokens.empty()) lines.pop_back();
  return lines;
}

enum class NumberStatus { ok, not_a_number, not_finite };

inline NumberStatus parse_double(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const char* first = token.data();
  const char* last = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(first, last, out);
  if (ec == std::errc::result_out_of_range) return NumberStatus::not_finite;
  if (ec != std::errc() || ptr != last) return NumberStatus::not_a_number;
  return std::isfinite(out) ? NumberStatus::ok : NumberStatus::not_finite;
}

inline bool parse_int(std::string_view token, long long& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && ptr == token.data() + token.size();
}

} // namespace dp::detail
