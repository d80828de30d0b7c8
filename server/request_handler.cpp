#include "request_handler.hpp"

#include <dp/protocol/access_token.hpp>

#include <algorithm>

namespace dp::server {

using namespace protocol;

namespace {

void refuse(Refusal code, const std::string& text, Reply& reply) {
  reply.frames.push_back(make_frame(ErrorMessage{code, text}));
  reply.end = std::string(refusal_name(code)) + ": " + text;
}

} // namespace

SharedFrame make_frame(const Message& message) { return std::make_shared<const std::vector<std::uint8_t>>(encode(message)); }

void RequestHandler::bad_frame(const Error& error, Reply& reply) const {
  refuse(Refusal::bad_frame, error.describe(), reply);
}

void RequestHandler::hello(Session& session, const Hello& hello, Reply& reply) const {
  if (hello.version_major != k_protocol_major)
    return refuse(Refusal::unsupported_version,
                  "client speaks protocol " + std::to_string(hello.version_major) + "." +
                      std::to_string(hello.version_minor) + ", this server " + std::to_string(k_protocol_major) +
                      "." + std::to_string(k_protocol_minor),
                  reply);
  // Before anything of the catalog: a client without the token learns only that it needs one.
  if (!token_.empty() && hello.token.empty())
    return refuse(Refusal::unauthorized, "this server needs an access token (--token-file)", reply);
  if (!token_.empty() && !token_matches(token_, hello.token))
    return refuse(Refusal::unauthorized, "wrong access token", reply);
  // Pieces sized so that a whole Chunk frame fits the client's cap.
  session.piece_bytes = std::min<std::uint32_t>(limits_.max_piece_bytes,
                                                hello.max_frame_bytes - std::uint32_t(k_chunk_fields_bytes));
  session.client_minor = hello.version_minor;
  session.phase = Phase::ready;
  reply.frames.push_back(make_frame(Welcome{k_protocol_major, std::min(hello.version_minor, k_protocol_minor),
                                            limits_.max_frame_bytes, session.piece_bytes, "dpserve"}));
}

void RequestHandler::open_model(Session& session, const OpenModel& open, Reply& reply) const {
  const CatalogEntry* entry = catalog_.find(open.name);
  if (!entry) {
    // Not fatal: the client may try another name.
    reply.frames.push_back(make_frame(ErrorMessage{Refusal::unknown_model, "no model '" + open.name + "'"}));
    return;
  }
  session.model = entry;
  session.scheduler.emplace(entry->chunks());
  session.scheduler->mark_held(open.held_chunks);
  session.view_done_due.reset();
  session.phase = Phase::open;
  // A 4.2 client reads the compressed table; an older one the plain ModelInfo.
  reply.frames.push_back(session.client_minor >= k_packed_model_info_minor ? entry->model_info_packed_frame
                                                                          : entry->model_info_frame);
}

void RequestHandler::handle(Session& session, const Message& message, Reply& reply) const {
  const MessageType type = message_type(message);
  auto unexpected = [&] {
    refuse(Refusal::unexpected_message, std::string(message_type_name(type)) + " is not expected here", reply);
  };
  if (session.phase == Phase::awaiting_hello) {
    if (const Hello* h = std::get_if<Hello>(&message)) return hello(session, *h, reply);
    return unexpected();
  }
  switch (type) {
  case MessageType::list_models: reply.frames.push_back(catalog_.model_list_frame()); return;
  case MessageType::open_model:
    if (session.phase == Phase::open) return unexpected(); // one model per session
    return open_model(session, std::get<OpenModel>(message), reply);
  case MessageType::view:
    if (session.phase != Phase::open) return unexpected();
    session.scheduler->set_view(std::get<View>(message));
    session.view_done_due = std::get<View>(message).sequence;
    return;
  case MessageType::cancel:
    if (session.phase != Phase::open) return unexpected();
    session.scheduler->cancel(std::get<Cancel>(message).chunks);
    return;
  case MessageType::dropped:
    if (session.phase != Phase::open) return unexpected();
    session.scheduler->forget(std::get<Dropped>(message).chunks);
    return;
  case MessageType::bye: reply.end = "client bye: " + std::get<Bye>(message).reason; return;
  default: return unexpected();
  }
}

} // namespace dp::server
