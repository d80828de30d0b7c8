// Scanning text inputs: whitespace-separated tokens, numbered lines (walked
// one at a time, or all at once with OBJ's backslash continuation), strict
// number parsing, and the "SOURCE:LINE: what" / "SOURCE: byte N: what" error
// forms. One scanner for every text parser (.bpt, OBJ, PLY, OFF, STL, XYZ).
//
// Limits: lines are split at '\n' only ('\r' counts as whitespace, so CRLF
// files read the same); line numbers are int (a text of more than 2^31 lines
// is not expected of a model file).
#pragma once

#include <dp/error.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace dp::text {

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Appends the whitespace-separated tokens of line to out.
inline void append_tokens(std::string_view line, std::vector<std::string_view>& out) {
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    std::size_t j = i;
    while (j < line.size() && !is_space(line[j])) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
}

// The line up to its first `comment` character (the whole line when comment is 0).
inline std::string_view strip_comment(std::string_view line, char comment) {
  if (comment == 0) return line;
  const auto c = line.find(comment);
  return c == std::string_view::npos ? line : line.substr(0, c);
}

// The tokens of one line, the comment from `comment` on dropped (0: no comments).
inline std::vector<std::string_view> split_tokens(std::string_view line, char comment = '#') {
  std::vector<std::string_view> out;
  append_tokens(strip_comment(line, comment), out);
  return out;
}

struct TextLine {
  int number = 0; // 1-based
  std::vector<std::string_view> tokens;
};

// The lines holding tokens, each with its tokens; '#' starts a comment. With
// backslash_continuation (OBJ) a line ending in '\' continues on the next,
// and the joined line keeps the first line's number.
inline std::vector<TextLine> split_lines(std::string_view text, bool backslash_continuation) {
  std::vector<TextLine> lines;
  int number = 0;
  bool continuing = false;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = strip_comment(text.substr(pos, end - pos), '#');
    ++number;
    pos = end + 1;
    bool continues = false;
    if (backslash_continuation) {
      const std::size_t last = line.find_last_not_of(" \t\r");
      if (last != std::string_view::npos && line[last] == '\\') {
        continues = true;
        line = line.substr(0, last);
      }
    }
    if (!continuing) lines.push_back(TextLine{number, {}});
    append_tokens(line, lines.back().tokens);
    continuing = continues;
    if (!continuing && lines.back().tokens.empty()) lines.pop_back();
    if (end == text.size()) break;
  }
  // A continuation on the last line leaves a line that may hold no token.
  if (!lines.empty() && lines.back().tokens.empty()) lines.pop_back();
  return lines;
}

// Walks a text one line at a time (for formats whose header says how many
// lines follow, and binary bodies after a text header); line() is 1-based.
class LineReader {
public:
  explicit LineReader(std::string_view text, std::size_t start = 0) : text_(text), pos_(start) {}
  // The next line's tokens; false at the end of the text.
  bool next(std::vector<std::string_view>& tokens, char comment = '#') {
    if (pos_ >= text_.size()) return false;
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    tokens.clear();
    append_tokens(strip_comment(text_.substr(pos_, end - pos_), comment), tokens);
    pos_ = end + 1;
    ++line_;
    return true;
  }
  // The next line with at least one token; false at the end.
  bool next_nonempty(std::vector<std::string_view>& tokens, char comment = '#') {
    while (next(tokens, comment))
      if (!tokens.empty()) return true;
    return false;
  }
  int line() const { return line_; }
  // Byte offset of the next line's start (may be one past the end).
  std::size_t offset() const { return pos_; }
  std::size_t bytes_left() const { return pos_ < text_.size() ? text_.size() - pos_ : 0; }

private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 0;
};

enum class NumberStatus { ok, not_a_number, not_finite };

// A decimal number, the whole token (a leading '+' allowed); not_finite for
// inf, nan and values out of double's range.
inline NumberStatus parse_number(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const char* last = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), last, out);
  if (ec == std::errc::result_out_of_range) return NumberStatus::not_finite;
  if (ec != std::errc() || ptr != last) return NumberStatus::not_a_number;
  return std::isfinite(out) ? NumberStatus::ok : NumberStatus::not_finite;
}

// parse_number for callers with one message for every failure.
inline bool parse_finite(std::string_view token, double& out) { return parse_number(token, out) == NumberStatus::ok; }

// A signed integer, the whole token (a leading '+' allowed).
inline bool parse_int(std::string_view token, long long& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && ptr == token.data() + token.size();
}

// A non-negative integer, the whole token (no sign).
inline bool parse_count(std::string_view token, std::uint64_t& out) {
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && ptr == token.data() + token.size();
}

// "SOURCE:LINE: what", ErrorCode::parse.
inline Error line_error(std::string_view source, int line, const std::string& what) {
  return make_error(ErrorCode::parse, std::string(source) + ":" + std::to_string(line) + ": " + what);
}

// "SOURCE: byte OFFSET: what".
inline Error byte_error(ErrorCode code, std::string_view source, std::size_t offset, const std::string& what) {
  return make_error(code, std::string(source) + ": byte " + std::to_string(offset) + ": " + what);
}

} // namespace dp::text
