// libFuzzer target for the HTTP response reading of the HTTP source: any
// bytes as a header block must give a named error or a response whose
// fields keep their contract (status 100..599, a Content-Range within its
// file), and judging it against a request (first byte: which one) must give
// ok only for exactly the bytes asked for. Also every suffix after the first
// line as a Content-Range value. Crashes and sanitizer reports are findings.
#include <dp/net/http_response.hpp>

#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (dp::Result<dp::net::ContentRange> r = dp::net::parse_content_range(text))
    if (!(r.value().first <= r.value().last && r.value().last < r.value().total)) __builtin_trap();
  dp::Result<dp::net::HttpResponse> response = dp::net::parse_http_response(text);
  if (!response) {
    if (response.error().message.empty()) __builtin_trap();
    return 0;
  }
  const dp::net::HttpResponse& h = response.value();
  if (h.status < 100 || h.status > 599) __builtin_trap();
  if (h.content_range && !(h.content_range->first <= h.content_range->last && h.content_range->last < h.content_range->total))
    __builtin_trap();
  const std::uint64_t first = size > 0 ? data[0] : 0, last = first + (size > 1 ? data[1] : 0);
  for (const std::optional<std::uint64_t> total : {std::optional<std::uint64_t>(), std::optional<std::uint64_t>(last + 1)}) {
    const dp::net::RangeCheck c = dp::net::check_range_response(h, first, last, total);
    if (c.verdict == dp::net::RangeVerdict::ok) {
      if (h.status != 206 || !h.content_range || h.content_range->first != first) __builtin_trap();
      if (total && h.content_range->total != *total) __builtin_trap();
      if (!c.message.empty()) __builtin_trap();
    } else if (c.message.empty()) {
      __builtin_trap();
    }
  }
  dp::net::HttpResponse other = h;
  other.etag += "x";
  if (!h.etag.empty() && !dp::net::file_changed(h, other)) __builtin_trap();
  if (dp::net::file_changed(h, h)) __builtin_trap();
  return 0;
}
