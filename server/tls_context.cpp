#include "tls_context.hpp"

#include <openssl/err.h>
#include <openssl/ssl.h>

namespace dp::server {

namespace {

// The latest OpenSSL error queued on this thread, as text, and the queue cleared.
std::string openssl_reason() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "unknown OpenSSL error";
  const char* reason = ERR_reason_error_string(e);
  return reason ? reason : "OpenSSL error " + std::to_string(e);
}

} // namespace

Result<std::shared_ptr<asio::ssl::context>> make_tls_context(const std::string& cert_file,
                                                             const std::string& key_file) {
  auto context = std::make_shared<asio::ssl::context>(asio::ssl::context::tls_server);
  SSL_CTX* ctx = context->native_handle();
  SSL_CTX_set_min_proto_version(ctx, TLS1_2_VERSION);
  SSL_CTX_set_options(ctx, SSL_OP_NO_RENEGOTIATION);
  if (SSL_CTX_use_certificate_chain_file(ctx, cert_file.c_str()) != 1)
    return make_error(ErrorCode::io, "TLS certificate " + cert_file + ": " + openssl_reason());
  if (SSL_CTX_use_PrivateKey_file(ctx, key_file.c_str(), SSL_FILETYPE_PEM) != 1)
    return make_error(ErrorCode::io, "TLS key " + key_file + ": " + openssl_reason());
  if (SSL_CTX_check_private_key(ctx) != 1)
    return make_error(ErrorCode::io, "TLS key " + key_file + " does not match the certificate " + cert_file + ": " +
                                         openssl_reason());
  return context;
}

} // namespace dp::server
