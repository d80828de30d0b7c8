#include <dp/error.hpp>

namespace dp {

const char* error_code_name(ErrorCode code) {
  switch (code) {
  case ErrorCode::ok: return "ok";
  case ErrorCode::io: return "io";
  case ErrorCode::parse: return "parse";
  case ErrorCode::non_finite: return "non_finite";
  case ErrorCode::invalid_argument: return "invalid_argument";
  case ErrorCode::degenerate: return "degenerate";
  case ErrorCode::bad_magic: return "bad_magic";
  case ErrorCode::unsupported_version: return "unsupported_version";
  case ErrorCode::truncated: return "truncated";
  case ErrorCode::out_of_range: return "out_of_range";
  case ErrorCode::checksum_mismatch: return "checksum_mismatch";
  case ErrorCode::unknown_codec: return "unknown_codec";
  case ErrorCode::corrupt: return "corrupt";
  case ErrorCode::unknown_type: return "unknown_type";
  case ErrorCode::too_large: return "too_large";
  }
  return "unknown_error";
}

std::string Error::describe() const { return std::string(error_code_name(code)) + ": " + message; }

} // namespace dp
