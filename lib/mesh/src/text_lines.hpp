// Line-by-line scanning of text inputs with line numbers, and strict numbers.
#pragma once

#include <dp/error.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace dp::mesh_detail {

// The whitespace-separated tokens of one line (comment from `comment` on dropped).
inline std::vector<std::string_view> split_tokens(std::string_view line, char comment = '#') {
  if (const auto c = line.find(comment); comment != 0 && c != std::string_view::npos) line = line.substr(0, c);
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == '\f' || line[i] == '\v')) ++i;
    std::size_t j = i;
    while (j < line.size() && !(line[j] == ' ' || line[j] == '\t' || line[j] == '\r' || line[j] == '\f' || line[j] == '\v')) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

// Walks a text one line at a time; line() is 1-based.
class LineReader {
public:
  LineReader(std::string_view text, std::size_t start = 0) : text_(text), pos_(start) {}
  // The next line's tokens; false at the end of the text.
  bool next(std::vector<std::string_view>& tokens, char comment = '#') {
    if (pos_ >= text_.size()) return false;
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    tokens = split_tokens(text_.substr(pos_, end - pos_), comment);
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
  std::size_t offset() const { return pos_; }
  std::size_t bytes_left() const { return pos_ < text_.size() ? text_.size() - pos_ : 0; }

private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 0;
};

// A finite decimal number, the whole token.
inline bool parse_double(std::string_view t, double& out) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  return r.ec == std::errc() && r.ptr == t.data() + t.size() && std::isfinite(out);
}

// A non-negative integer, the whole token.
inline bool parse_count(std::string_view t, std::uint64_t& out) {
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

inline Error line_error(std::string_view source, int line, const std::string& what) {
  return make_error(ErrorCode::parse, std::string(source) + ":" + std::to_string(line) + ": " + what);
}

inline Error byte_error(ErrorCode code, std::string_view source, std::size_t offset, const std::string& what) {
  return make_error(code, std::string(source) + ": byte " + std::to_string(offset) + ": " + what);
}

} // namespace dp::mesh_detail
