#include <dp/net/http_response.hpp>

#include <algorithm>
#include <cctype>
#include <vector>

namespace dp::net {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

// A decimal number of at most 19 digits (fits uint64 with no overflow check needed), the whole of `s`.
std::optional<std::uint64_t> parse_u64(std::string_view s) {
  if (s.empty() || s.size() > 19) return std::nullopt;
  std::uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + std::uint64_t(c - '0');
  }
  return v;
}

Error bad(const std::string& what) { return Error{ErrorCode::corrupt, "HTTP response: " + what}; }

// "HTTP/1.1 206 Partial Content" -> 206.
std::optional<int> parse_status_line(std::string_view line) {
  if (line.substr(0, 5) != "HTTP/") return std::nullopt;
  const std::size_t space = line.find(' ');
  if (space == std::string_view::npos) return std::nullopt;
  const std::string_view code = line.substr(space + 1, 3);
  const std::optional<std::uint64_t> v = parse_u64(code);
  if (code.size() != 3 || !v || *v < 100 || *v > 599) return std::nullopt;
  if (line.size() > space + 4 && line[space + 4] != ' ') return std::nullopt;
  return int(*v);
}

} // namespace

Result<ContentRange> parse_content_range(std::string_view value) {
  value = trim(value);
  if (value.size() < 6 || !iequals(value.substr(0, 6), "bytes ")) return bad("Content-Range '" + std::string(value) + "' is not in bytes");
  value = trim(value.substr(6));
  const std::size_t dash = value.find('-'), slash = value.find('/');
  if (dash == std::string_view::npos || slash == std::string_view::npos || dash > slash)
    return bad("Content-Range '" + std::string(value) + "' is not FIRST-LAST/TOTAL");
  const std::optional<std::uint64_t> first = parse_u64(value.substr(0, dash)),
                                     last = parse_u64(value.substr(dash + 1, slash - dash - 1)),
                                     total = parse_u64(value.substr(slash + 1));
  if (!total) return bad("Content-Range '" + std::string(value) + "' gives no file size");
  if (!first || !last || *first > *last || *last >= *total)
    return bad("Content-Range '" + std::string(value) + "' is not a range within the file");
  return ContentRange{*first, *last, *total};
}

Result<HttpResponse> parse_http_response(std::string_view headers) {
  if (headers.size() > k_max_http_header_bytes)
    return Error{ErrorCode::too_large, "HTTP response: header block of " + std::to_string(headers.size()) +
                                           " bytes, over the " + std::to_string(k_max_http_header_bytes) + " accepted"};
  std::optional<HttpResponse> r;
  while (!headers.empty()) {
    const std::size_t eol = headers.find('\n');
    const std::string_view line = trim(headers.substr(0, eol));
    headers = eol == std::string_view::npos ? std::string_view() : headers.substr(eol + 1);
    if (line.empty()) continue; // the end of one response's block (another may follow)
    if (line.substr(0, 5) == "HTTP/") {
      const std::optional<int> status = parse_status_line(line);
      if (!status) return bad("malformed status line '" + std::string(line.substr(0, 80)) + "'");
      r = HttpResponse{};
      r->status = *status;
      continue;
    }
    if (!r) return bad("no status line");
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos || colon == 0) return bad("malformed header line '" + std::string(line.substr(0, 80)) + "'");
    const std::string_view name = trim(line.substr(0, colon)), value = trim(line.substr(colon + 1));
    if (iequals(name, "Content-Range")) {
      Result<ContentRange> range = parse_content_range(value);
      if (!range) return range.error();
      r->content_range = range.value();
    } else if (iequals(name, "Content-Length")) {
      const std::optional<std::uint64_t> n = parse_u64(value);
      if (!n) return bad("Content-Length '" + std::string(value.substr(0, 40)) + "' is not a number");
      r->content_length = n;
    } else if (iequals(name, "ETag")) {
      r->etag = std::string(value);
    } else if (iequals(name, "Last-Modified")) {
      r->last_modified = std::string(value);
    }
  }
  if (!r) return bad("no status line");
  return *r;
}

std::string http_status_name(int status) {
  static const std::vector<std::pair<int, const char*>> names = {
      {200, "OK"}, {206, "Partial Content"}, {301, "Moved Permanently"}, {302, "Found"}, {304, "Not Modified"},
      {307, "Temporary Redirect"}, {308, "Permanent Redirect"}, {400, "Bad Request"}, {401, "Unauthorized"},
      {403, "Forbidden"}, {404, "Not Found"}, {405, "Method Not Allowed"}, {408, "Request Timeout"},
      {410, "Gone"}, {412, "Precondition Failed"}, {416, "Range Not Satisfiable"}, {429, "Too Many Requests"},
      {500, "Internal Server Error"}, {502, "Bad Gateway"}, {503, "Service Unavailable"}, {504, "Gateway Timeout"}};
  for (const auto& [code, name] : names)
    if (code == status) return std::to_string(code) + " " + name;
  return "HTTP status " + std::to_string(status);
}

RangeCheck check_range_response(const HttpResponse& response, std::uint64_t first, std::uint64_t last,
                                std::optional<std::uint64_t> total) {
  const std::string asked = "bytes " + std::to_string(first) + "-" + std::to_string(last);
  const int s = response.status;
  if (s == 206) {
    if (!response.content_range) return {RangeVerdict::refused, "206 Partial Content without a Content-Range for " + asked};
    const ContentRange& c = *response.content_range;
    // A range running past the end of the file comes back cut at its end (RFC 9110 14.1.2).
    if (c.first != first || (c.last != last && !(last > c.last && c.last + 1 == c.total)))
      return {RangeVerdict::refused, "asked for " + asked + ", the server sent bytes " + std::to_string(c.first) + "-" +
                                         std::to_string(c.last)};
    if (total && c.total != *total)
      return {RangeVerdict::refused, "the store changed on the server: it is now " + std::to_string(c.total) +
                                         " bytes, it was " + std::to_string(*total)};
    if (response.content_length && *response.content_length != c.last - c.first + 1)
      return {RangeVerdict::refused, "Content-Length " + std::to_string(*response.content_length) + " for " + asked};
    return {RangeVerdict::ok, {}};
  }
  if (s == 200)
    return {RangeVerdict::range_ignored,
            "the server ignores Range requests (200 OK with the whole file" +
                (response.content_length ? ", " + std::to_string(*response.content_length) + " bytes," : std::string(",")) +
                " instead of 206 Partial Content): refused, not downloaded whole; enable byte ranges on the server"};
  if (s >= 500 || s == 408 || s == 429) return {RangeVerdict::retry, http_status_name(s) + " for " + asked};
  std::string why = http_status_name(s) + " for " + asked;
  if (s == 401) why += " (the server wants credentials: --header \"Authorization: ...\")";
  if (s == 403) why += " (the credentials sent, if any, are not allowed)";
  return {RangeVerdict::refused, why};
}

std::optional<std::string> file_changed(const HttpResponse& first, const HttpResponse& now) {
  if (!first.etag.empty() && !now.etag.empty() && first.etag != now.etag)
    return "ETag " + now.etag + ", was " + first.etag;
  if (!first.last_modified.empty() && !now.last_modified.empty() && first.last_modified != now.last_modified)
    return "Last-Modified " + now.last_modified + ", was " + first.last_modified;
  if (first.content_range && now.content_range && first.content_range->total != now.content_range->total)
    return "size " + std::to_string(now.content_range->total) + " bytes, was " + std::to_string(first.content_range->total);
  return std::nullopt;
}

} // namespace dp::net
