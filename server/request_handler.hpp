// What the server answers to each message a client sends, given the session's
// state. Knows nothing of sockets: the connection carries the replies out and
// streams the chunks the session's scheduler hands it.
#pragma once

#include "catalog.hpp"
#include "limits.hpp"
#include "session.hpp"

#include <dp/protocol/messages.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace dp::server {

using SharedFrame = std::shared_ptr<const std::vector<std::uint8_t>>;

struct Reply {
  std::vector<SharedFrame> frames; // to send, in order, before any further chunk
  std::optional<std::string> end;  // when set: close after sending the frames; why, for the log
};

SharedFrame make_frame(const protocol::Message& message);

class RequestHandler {
public:
  // token: the access token a Hello must carry (empty: none needed).
  RequestHandler(const Catalog& catalog, const Limits& limits, std::string token = {})
      : catalog_(catalog), limits_(limits), token_(std::move(token)) {}

  void handle(Session& session, const protocol::Message& message, Reply& reply) const;
  // The client sent a frame that does not decode: refuse it and end the session.
  void bad_frame(const Error& error, Reply& reply) const;

private:
  void hello(Session& session, const protocol::Hello& hello, Reply& reply) const;
  void open_model(Session& session, const protocol::OpenModel& open, Reply& reply) const;
  const Catalog& catalog_;
  const Limits& limits_;
  std::string token_;
};

} // namespace dp::server
