#include <dp/net/access.hpp>
#include <dp/protocol/access_token.hpp>

namespace dp::net {

Status set_access(ReceiverOptions& options, bool tls, const std::string& ca_file, const std::string& token_file) {
  if (!ca_file.empty() && !tls) return make_error(ErrorCode::invalid_argument, "--ca needs --tls");
  options.tls = tls;
  options.ca_file = ca_file;
  if (token_file.empty()) return {};
  Result<std::string> token = protocol::read_token_file(token_file);
  if (!token) return token.error();
  options.token = std::move(token.value());
  return {};
}

} // namespace dp::net
