// The access options dpview and dpfetch share (--tls, --ca, --token-file),
// checked and put into ReceiverOptions.
#pragma once

#include <dp/error.hpp>
#include <dp/net/receiver.hpp>

#include <string>

namespace dp::net {

// Errors: invalid_argument (--ca without --tls), and read_token_file()'s
// (protocol/access_token.hpp), which never quote the token.
Status set_access(ReceiverOptions& options, bool tls, const std::string& ca_file, const std::string& token_file);

} // namespace dp::net
