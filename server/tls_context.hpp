// The server's TLS settings: a certificate chain and its private key (PEM),
// loaded once at start into the context every TLS connection shares.
#pragma once

#include <dp/error.hpp>

#include <asio/ssl/context.hpp>

#include <memory>
#include <string>

namespace dp::server {

// TLS 1.2 or later. Errors (io) name the file and OpenSSL's reason: a file
// that is missing or not PEM, or a key that does not match the certificate.
Result<std::shared_ptr<asio::ssl::context>> make_tls_context(const std::string& cert_file, const std::string& key_file);

} // namespace dp::server
