// Access tokens: what a server's --token-file and a client's --token-file
// hold, sent in Hello (messages.hpp) and compared by the server.
#pragma once

#include <dp/error.hpp>

#include <string>
#include <string_view>

namespace dp::protocol {

// The token in a file: its first line without the line end (\n or \r\n);
// printable ASCII without spaces (0x21..0x7E), 1..k_max_token_bytes bytes.
// Errors name the file, never its content: io (cannot read), invalid_argument
// (empty, too long, or a byte outside that range).
Result<std::string> read_token_file(const std::string& path);

// Whether `given` equals `expected`, in time that depends on expected's
// length only, never on where the two first differ (so a client cannot guess
// a token byte by byte from the server's answer times).
bool token_matches(std::string_view expected, std::string_view given);

} // namespace dp::protocol
