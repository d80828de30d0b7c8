#include <dp/protocol/access_token.hpp>
#include <dp/protocol/messages.hpp>

#include <fstream>

namespace dp::protocol {

Result<std::string> read_token_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::io, "cannot read the token file " + path);
  // One byte past the limit and its line end is enough to tell a long token.
  std::string text(k_max_token_bytes + 3, '\0');
  in.read(text.data(), std::streamsize(text.size()));
  if (in.bad()) return make_error(ErrorCode::io, "cannot read the token file " + path);
  text.resize(std::size_t(in.gcount()));
  if (const std::size_t eol = text.find('\n'); eol != std::string::npos) text.resize(eol);
  if (!text.empty() && text.back() == '\r') text.pop_back();
  if (text.empty()) return make_error(ErrorCode::invalid_argument, "the token file " + path + " holds no token");
  if (text.size() > k_max_token_bytes)
    return make_error(ErrorCode::invalid_argument, "the token in " + path + " is longer than " +
                                                       std::to_string(k_max_token_bytes) + " bytes");
  for (const char c : text)
    if (c < 0x21 || c > 0x7E)
      return make_error(ErrorCode::invalid_argument,
                        "the token in " + path + " has a byte that is not printable ASCII (or a space)");
  return text;
}

bool token_matches(std::string_view expected, std::string_view given) {
  // Every byte of expected is looked at whatever the outcome; the length
  // difference is folded in rather than returned early.
  unsigned diff = expected.size() == given.size() ? 0u : 1u;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const unsigned char g = i < given.size() ? static_cast<unsigned char>(given[i]) : 0u;
    diff |= static_cast<unsigned char>(expected[i]) ^ g;
  }
  return diff == 0;
}

} // namespace dp::protocol
