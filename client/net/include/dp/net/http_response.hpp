// What an HTTP server said in answer to one range request, parsed from the
// response's header block, and what that answer means for a reader of a
// store (http_source.hpp). No transfer here: the transfer code hands these
// functions the header text libcurl received, so they are tested and fuzzed
// on their own. Nothing in a response is trusted: sizes are parsed with
// overflow checks and compared with what was asked for.
#pragma once

#include <dp/error.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace dp::net {

// A header block longer than this is refused (real ones are a few hundred bytes).
inline constexpr std::size_t k_max_http_header_bytes = 64 * 1024;

// "Content-Range: bytes FIRST-LAST/TOTAL": bytes FIRST..LAST inclusive of a
// file of TOTAL bytes; FIRST <= LAST < TOTAL.
struct ContentRange {
  std::uint64_t first = 0, last = 0, total = 0;
};

struct HttpResponse {
  int status = 0; // 100..599
  std::optional<ContentRange> content_range;
  std::optional<std::uint64_t> content_length;
  // Validators as sent (empty when absent): a change between responses means the file changed.
  std::string etag, last_modified;
};

// The value of a Content-Range header ("bytes 0-255/68140"); an unknown total
// ("*") or a malformed one is a named error (corrupt).
Result<ContentRange> parse_content_range(std::string_view value);

// A response's header block: a status line "HTTP/V NNN [reason]", then
// "Name: value" lines ended by CRLF or LF; names case-insensitive, values
// trimmed. When the block holds several responses (an interim 1xx, or
// redirects libcurl reports), the last status line starts the one returned.
// A named error for a block over k_max_http_header_bytes, without a status
// line, with a malformed one, or with a malformed Content-Range or
// Content-Length.
Result<HttpResponse> parse_http_response(std::string_view headers);

// "206 Partial Content", "401 Unauthorized", ...: the code and its standard
// reason phrase ("HTTP status 599" for a code without one).
std::string http_status_name(int status);

// What a response to a request for bytes [first, last] means.
enum class RangeVerdict {
  ok,            // 206 with the bytes asked for (cut at the end of the file when asked past it)
  range_ignored, // 200: the server ignores Range and would send the whole file
  refused,       // 401, 403, 404, 416, another 4xx, 3xx or a mismatched 206: trying again cannot help
  retry,         // 5xx (or 408, 429): the server may answer next time
};
struct RangeCheck {
  RangeVerdict verdict = RangeVerdict::refused;
  std::string message; // empty for ok; else names the status and the reason
};
// total: the file's size when known from an earlier response (the answer's
// Content-Range total must then equal it).
RangeCheck check_range_response(const HttpResponse& response, std::uint64_t first, std::uint64_t last,
                                std::optional<std::uint64_t> total);

// Whether `now` describes another file than `first` did: a different ETag,
// Last-Modified or Content-Range total. A description of the change, or
// nullopt when it is the same file (validators a server does not send are
// not compared).
std::optional<std::string> file_changed(const HttpResponse& first, const HttpResponse& now);

} // namespace dp::net
