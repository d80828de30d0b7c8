#include "model_info_packing.hpp"

#include <dp/bytes.hpp>
#include <dp/protocol/messages.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <type_traits>

namespace dp::protocol {
namespace {

using detail::k_chunk_entry_wire_bytes;

// Writes a payload; strings longer than their limit are cut (encoders never
// produce what decoders refuse).
class PayloadWriter {
public:
  explicit PayloadWriter(std::vector<std::uint8_t>& out) : w_(out) {}
  template <class T>
  void put(T value) {
    w_.put(value);
  }
  void put_string(const std::string& s, std::size_t limit) {
    const std::size_t n = std::min(s.size(), limit);
    w_.put(std::uint16_t(n));
    w_.put_bytes(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), n));
  }
  void put_vec3(const glm::dvec3& v) {
    for (int k = 0; k < 3; ++k) w_.put(v[k]);
  }
  void put_vec3(const glm::vec3& v) {
    for (int k = 0; k < 3; ++k) w_.put(v[k]);
  }
  void put_bytes(std::span<const std::uint8_t> bytes) { w_.put_bytes(bytes); }
  void put_ids(const std::vector<std::uint32_t>& ids) {
    w_.put(std::uint32_t(ids.size()));
    for (std::uint32_t id : ids) w_.put(id);
  }

private:
  ByteWriter w_;
};

// Reads a payload, remembering the first problem and the field it was in.
class PayloadReader {
public:
  PayloadReader(std::span<const std::uint8_t> payload, MessageType type) : r_(payload), type_(type) {}

  template <class T>
  void get(T& value, const char* field) {
    if (!error_ && !r_.get(value)) truncated(field);
  }
  template <class T>
  void get_finite(T& value, const char* field) {
    get(value, field);
    if (!error_ && !std::isfinite(value)) fail(ErrorCode::out_of_range, field, "is not finite");
  }
  template <class V>
  void get_vec3(V& v, const char* field) {
    for (int k = 0; k < 3; ++k) get_finite(v[k], field);
  }
  void get_string(std::string& out, std::size_t limit, const char* field) {
    std::uint16_t n = 0;
    get(n, field);
    if (error_) return;
    if (n > limit) return fail(ErrorCode::too_large, field, "is " + std::to_string(n) + " bytes, the limit is " +
                                                               std::to_string(limit));
    std::span<const std::uint8_t> bytes;
    if (!r_.get_bytes(n, bytes)) return truncated(field);
    out.assign(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  // A u32 count of items of item_bytes each, checked against what is left
  // before anything is allocated for them.
  std::uint32_t get_count(std::size_t item_bytes, const char* field) {
    std::uint32_t n = 0;
    get(n, field);
    if (error_) return 0;
    if (std::uint64_t(n) * item_bytes > r_.remaining()) {
      truncated(field);
      return 0;
    }
    return n;
  }
  void get_ids(std::vector<std::uint32_t>& ids, const char* field) {
    const std::uint32_t n = get_count(4, field);
    ids.resize(n);
    for (std::uint32_t& id : ids) get(id, field);
  }
  std::span<const std::uint8_t> rest() {
    std::span<const std::uint8_t> bytes;
    r_.get_bytes(r_.remaining(), bytes);
    return bytes;
  }
  void check(bool condition, const char* field, const std::string& what) {
    if (!error_ && !condition) fail(ErrorCode::out_of_range, field, what);
  }
  void fail(ErrorCode code, const char* field, const std::string& what) {
    if (!error_) error_ = make_error(code, std::string(message_type_name(type_)) + "." + field + " " + what);
  }
  // The message, or the first error; bytes left over are an error too.
  template <class M>
  Result<Message> finish(M message) {
    if (!error_ && r_.remaining() != 0)
      error_ = make_error(ErrorCode::corrupt, std::string(message_type_name(type_)) + ": " +
                                                  std::to_string(r_.remaining()) + " bytes after the last field");
    if (error_) return *error_;
    return Message(std::move(message));
  }
  bool failed() const { return error_.has_value(); }

private:
  void truncated(const char* field) {
    fail(ErrorCode::truncated, field, "runs past the end of the payload");
  }
  ByteReader r_;
  MessageType type_;
  std::optional<Error> error_;
};

void encode_payload(const Hello& m, PayloadWriter& w) {
  w.put(m.version_major);
  w.put(m.version_minor);
  w.put(m.max_frame_bytes);
  w.put_string(m.agent, k_max_text_bytes);
  if (m.version_major == k_protocol_major) w.put_string(m.token, k_max_token_bytes);
  else w.put_bytes(m.other_version_fields);
}
void encode_payload(const Welcome& m, PayloadWriter& w) {
  w.put(m.version_major);
  w.put(m.version_minor);
  w.put(m.max_frame_bytes);
  w.put(m.max_piece_bytes);
  w.put_string(m.agent, k_max_text_bytes);
}
void encode_payload(const ListModels&, PayloadWriter&) {}
void encode_payload(const ModelList& m, PayloadWriter& w) {
  w.put(std::uint32_t(m.models.size()));
  for (const ModelSummary& s : m.models) {
    w.put_string(s.name, k_store_model_name_bytes - 1);
    w.put(s.codec);
    w.put(s.dp_count);
    w.put(s.chunk_count);
    w.put(s.payload_bytes);
  }
}
void encode_payload(const OpenModel& m, PayloadWriter& w) {
  w.put_string(m.name, k_store_model_name_bytes - 1);
  w.put_ids(m.held_chunks);
}
void encode_payload(const ModelInfo& m, PayloadWriter& w) {
  const StoreHeader& h = m.header;
  w.put_string(h.model_name, k_store_model_name_bytes - 1);
  w.put(h.version_major);
  w.put(h.version_minor);
  w.put(std::uint32_t(h.codec));
  w.put(h.dp_count);
  w.put(h.patch_count);
  w.put(h.epsilon);
  w.put(h.delta);
  w.put_vec3(h.bounds_min);
  w.put_vec3(h.bounds_max);
  w.put_vec3(h.origin);
  w.put(h.dpq.position_step);
  w.put(h.dpq.frame_step);
  w.put(h.dpq.curvature_floor);
  w.put(h.level_count);
  w.put(std::uint32_t(m.chunks.size()));
  for (const ChunkInfo& c : m.chunks)
    for_each_chunk_field(
        [&](const char*, bool file_only, const auto& field) {
          if (file_only) return;
          if constexpr (std::is_same_v<std::decay_t<decltype(field)>, glm::vec3>) w.put_vec3(field);
          else w.put(field);
        },
        c);
}
void encode_payload(const PackedModelInfo& m, PayloadWriter& w) {
  std::vector<std::uint8_t> raw;
  PayloadWriter rw(raw);
  encode_payload(m.info, rw);
  w.put_bytes(detail::pack_model_info(raw, std::uint32_t(m.info.chunks.size())));
}
void encode_payload(const View& m, PayloadWriter& w) {
  w.put(m.sequence);
  w.put(m.flags);
  w.put_vec3(m.camera.eye);
  w.put_vec3(m.camera.target);
  w.put_vec3(m.camera.up);
  w.put(m.camera.fov_y_degrees);
  w.put(m.camera.aspect);
  w.put(m.camera.z_near);
  w.put(m.camera.z_far);
  w.put(m.viewport_width);
  w.put(m.viewport_height);
  w.put(m.error_budget_pixels);
}
void encode_payload(const Cancel& m, PayloadWriter& w) { w.put_ids(m.chunks); }
void encode_payload(const Dropped& m, PayloadWriter& w) { w.put_ids(m.chunks); }
void encode_payload(const ErrorMessage& m, PayloadWriter& w) {
  w.put(std::uint16_t(m.code));
  w.put_string(m.text, k_max_text_bytes);
}
void encode_payload(const Bye& m, PayloadWriter& w) { w.put_string(m.reason, k_max_text_bytes); }
void encode_payload(const ViewDone& m, PayloadWriter& w) {
  w.put(m.sequence);
  w.put(m.chunks_sent);
}

// The fields Hello and Welcome open with: protocol version and the peer's frame cap.
template <class HelloOrWelcome>
void get_version_and_frame_cap(PayloadReader& r, HelloOrWelcome& m) {
  r.get(m.version_major, "version_major");
  r.get(m.version_minor, "version_minor");
  r.get(m.max_frame_bytes, "max_frame_bytes");
  r.check(m.max_frame_bytes >= k_min_frame_cap, "max_frame_bytes",
          "is below the minimum of " + std::to_string(k_min_frame_cap));
}

Result<Message> decode_hello(PayloadReader& r) {
  Hello m;
  get_version_and_frame_cap(r, m);
  r.get_string(m.agent, k_max_text_bytes, "agent");
  if (r.failed()) return r.finish(std::move(m));
  if (m.version_major == k_protocol_major) {
    r.get_string(m.token, k_max_token_bytes, "token");
  } else {
    const std::span<const std::uint8_t> rest = r.rest();
    m.other_version_fields.assign(rest.begin(), rest.end());
  }
  return r.finish(std::move(m));
}

Result<Message> decode_welcome(PayloadReader& r) {
  Welcome m;
  get_version_and_frame_cap(r, m);
  r.get(m.max_piece_bytes, "max_piece_bytes");
  r.check(m.max_piece_bytes > 0, "max_piece_bytes", "is 0");
  r.get_string(m.agent, k_max_text_bytes, "agent");
  return r.finish(std::move(m));
}

Result<Message> decode_model_list(PayloadReader& r) {
  ModelList m;
  // Smallest entry: an empty name (2) + codec, dp count, chunk count, bytes.
  m.models.resize(r.get_count(2 + 4 + 8 + 4 + 8, "models"));
  for (ModelSummary& s : m.models) {
    r.get_string(s.name, k_store_model_name_bytes - 1, "name");
    r.get(s.codec, "codec");
    r.get(s.dp_count, "dp_count");
    r.get(s.chunk_count, "chunk_count");
    r.get(s.payload_bytes, "payload_bytes");
  }
  return r.finish(std::move(m));
}

Result<Message> decode_open_model(PayloadReader& r) {
  OpenModel m;
  r.get_string(m.name, k_store_model_name_bytes - 1, "name");
  r.get_ids(m.held_chunks, "held_chunks");
  return r.finish(std::move(m));
}

Result<Message> decode_model_info(PayloadReader& r) {
  ModelInfo m;
  StoreHeader& h = m.header;
  std::uint32_t codec = 0;
  r.get_string(h.model_name, k_store_model_name_bytes - 1, "model_name");
  r.get(h.version_major, "version_major");
  r.get(h.version_minor, "version_minor");
  r.get(codec, "codec");
  h.codec = Codec(codec); // a codec this build lacks is reported when a chunk is decoded
  r.get(h.dp_count, "dp_count");
  r.get(h.patch_count, "patch_count");
  r.get_finite(h.epsilon, "epsilon");
  r.get_finite(h.delta, "delta");
  if (!r.failed()) {
    const Status s = validate_epsilon_delta(h.epsilon, h.delta);
    r.check(s.ok(), "epsilon/delta", s ? "" : s.error().message);
  }
  r.get_vec3(h.bounds_min, "bounds_min");
  r.get_vec3(h.bounds_max, "bounds_max");
  r.get_vec3(h.origin, "origin");
  r.get_finite(h.dpq.position_step, "dpq_position_step");
  r.get_finite(h.dpq.frame_step, "dpq_frame_step");
  r.get_finite(h.dpq.curvature_floor, "dpq_curvature_floor");
  r.get(h.level_count, "level_count");
  r.check(h.level_count >= 1 && h.level_count <= k_store_max_levels, "level_count", "is outside 1.." +
                                                                        std::to_string(k_store_max_levels));
  if (!r.failed())
    r.check(codec_has_dpq_params(h.codec) ? validate_dpq_params(h.dpq).ok() : h.dpq == DpqParams{}, "dpq",
            codec_has_dpq_params(h.codec) ? "parameters are out of range" : "parameters must be zero for this codec");
  const std::uint32_t n = r.get_count(k_chunk_entry_wire_bytes, "chunks");
  r.check(n <= k_store_max_chunks, "chunks", "count " + std::to_string(n) + " exceeds the store limit");
  if (r.failed()) return r.finish(std::move(m));
  m.chunks.resize(n);
  std::uint64_t dp_total = 0;
  for (ChunkInfo& c : m.chunks) {
    for_each_chunk_field(
        [&](const char* name, bool file_only, auto& field) {
          using T = std::decay_t<decltype(field)>;
          if (file_only) return;
          if constexpr (std::is_same_v<T, glm::vec3>) r.get_vec3(field, name);
          else if constexpr (std::is_floating_point_v<T>) r.get_finite(field, name);
          else r.get(field, name);
        },
        c);
    r.check(c.dp_count == 0 || glm::all(glm::lessThanEqual(c.bounds_min, c.bounds_max)), "bounds",
            "min exceeds max");
    r.check(c.cone_cos >= -1.0f && c.cone_cos <= 1.0f, "cone_cos", "is outside [-1, 1]");
    // 0 and 0: the header's (ChunkInfo's convention).
    r.check((c.epsilon == 0.0 && c.delta == 0.0) || (c.epsilon > 0.0 && c.epsilon <= 1.0 && c.delta > 0.0), "epsilon",
            "or delta of a chunk out of range");
    dp_total += c.dp_count;
  }
  if (!r.failed())
    if (Status s = check_hierarchy(m.chunks, h.level_count); !s) r.fail(ErrorCode::corrupt, "chunks", s.error().message);
  h.chunk_count = n;
  if (!r.failed() && dp_total != h.dp_count)
    r.fail(ErrorCode::corrupt, "dp_count", std::to_string(h.dp_count) + " disagrees with the chunks' " +
                                               std::to_string(dp_total));
  return r.finish(std::move(m));
}

// Unpacked, then checked field by field as a ModelInfo is.
Result<Message> decode_model_info_packed(std::span<const std::uint8_t> payload) {
  Result<std::vector<std::uint8_t>> raw = detail::unpack_model_info(payload);
  if (!raw) return raw.error();
  PayloadReader r(raw.value(), MessageType::model_info_packed);
  Result<Message> info = decode_model_info(r);
  if (!info) return info.error();
  return Message(PackedModelInfo{std::get<ModelInfo>(std::move(info.value()))});
}

Result<Message> decode_view(PayloadReader& r) {
  View m;
  Camera& c = m.camera;
  r.get(m.sequence, "sequence");
  r.get(m.flags, "flags");
  r.check((m.flags & ~k_view_known_flags) == 0, "flags", "has unknown bits");
  r.get_vec3(c.eye, "eye");
  r.get_vec3(c.target, "target");
  r.get_vec3(c.up, "up");
  r.get_finite(c.fov_y_degrees, "fov_y_degrees");
  r.check(c.fov_y_degrees > 0.0 && c.fov_y_degrees < 180.0, "fov_y_degrees", "is outside (0, 180)");
  r.get_finite(c.aspect, "aspect");
  r.check(c.aspect > 0.0, "aspect", "is not positive");
  r.get_finite(c.z_near, "z_near");
  r.get_finite(c.z_far, "z_far");
  r.check(c.z_near > 0.0 && c.z_far > c.z_near, "z_near", "and z_far do not satisfy 0 < near < far");
  if (!r.failed()) {
    const glm::dvec3 forward = c.target - c.eye;
    r.check(glm::length(forward) > 0.0, "target", "equals eye");
    r.check(glm::length(glm::cross(forward, c.up)) > 0.0, "up", "is zero or parallel to the view direction");
  }
  r.get(m.viewport_width, "viewport_width");
  r.get(m.viewport_height, "viewport_height");
  r.check(m.viewport_width >= 1 && m.viewport_width <= k_max_viewport_pixels && m.viewport_height >= 1 &&
              m.viewport_height <= k_max_viewport_pixels,
          "viewport", "is outside 1.." + std::to_string(k_max_viewport_pixels) + " pixels");
  r.get_finite(m.error_budget_pixels, "error_budget_pixels");
  r.check(m.error_budget_pixels > 0.0f, "error_budget_pixels", "is not positive");
  return r.finish(std::move(m));
}

Result<Message> decode_chunk(PayloadReader& r) {
  Chunk m;
  std::uint8_t reserved[3] = {};
  r.get(m.chunk, "chunk");
  r.get(m.level, "level");
  for (std::uint8_t& b : reserved) r.get(b, "reserved");
  r.check(reserved[0] == 0 && reserved[1] == 0 && reserved[2] == 0, "reserved", "is not zero");
  r.get(m.total_bytes, "total_bytes");
  r.get(m.offset, "offset");
  if (!r.failed()) {
    m.piece = r.rest();
    r.check(m.offset <= m.total_bytes && m.piece.size() <= m.total_bytes - m.offset, "piece",
            "[" + std::to_string(m.offset) + ", +" + std::to_string(m.piece.size()) +
                ") runs past the chunk's total of " + std::to_string(m.total_bytes) + " bytes");
  }
  return r.finish(m);
}

Result<Message> decode_cancel(PayloadReader& r) {
  Cancel m;
  r.get_ids(m.chunks, "chunks");
  return r.finish(std::move(m));
}

Result<Message> decode_dropped(PayloadReader& r) {
  Dropped m;
  r.get_ids(m.chunks, "chunks");
  return r.finish(std::move(m));
}

Result<Message> decode_error(PayloadReader& r) {
  ErrorMessage m;
  std::uint16_t code = 0;
  r.get(code, "code");
  m.code = Refusal(code);
  r.get_string(m.text, k_max_text_bytes, "text");
  return r.finish(std::move(m));
}

Result<Message> decode_bye(PayloadReader& r) {
  Bye m;
  r.get_string(m.reason, k_max_text_bytes, "reason");
  return r.finish(std::move(m));
}

Result<Message> decode_view_done(PayloadReader& r) {
  ViewDone m;
  r.get(m.sequence, "sequence");
  r.get(m.chunks_sent, "chunks_sent");
  return r.finish(m);
}

} // namespace

bool operator==(const ModelInfo& a, const ModelInfo& b) {
  const StoreHeader &x = a.header, &y = b.header;
  // Every field the wire carries (payload_offset and flags are the file's).
  auto same_chunk = [](const ChunkInfo& p, const ChunkInfo& q) {
    bool same = true;
    for_each_chunk_field([&](const char*, bool file_only, const auto& a, const auto& b) { same &= file_only || a == b; },
                         p, q);
    return same;
  };
  return x.model_name == y.model_name && x.version_major == y.version_major && x.version_minor == y.version_minor &&
         x.codec == y.codec && x.chunk_count == y.chunk_count && x.dp_count == y.dp_count &&
         x.patch_count == y.patch_count && x.epsilon == y.epsilon && x.delta == y.delta && x.dpq == y.dpq &&
         x.bounds_min == y.bounds_min && x.bounds_max == y.bounds_max && x.origin == y.origin &&
         std::equal(a.chunks.begin(), a.chunks.end(), b.chunks.begin(), b.chunks.end(), same_chunk);
}

bool operator==(const View& a, const View& b) {
  const Camera &x = a.camera, &y = b.camera;
  return a.sequence == b.sequence && a.flags == b.flags && x.eye == y.eye && x.target == y.target && x.up == y.up &&
         x.fov_y_degrees == y.fov_y_degrees && x.aspect == y.aspect && x.z_near == y.z_near && x.z_far == y.z_far &&
         a.viewport_width == b.viewport_width && a.viewport_height == b.viewport_height &&
         a.error_budget_pixels == b.error_budget_pixels;
}

bool operator==(const Chunk& a, const Chunk& b) {
  return a.chunk == b.chunk && a.level == b.level && a.total_bytes == b.total_bytes && a.offset == b.offset &&
         std::equal(a.piece.begin(), a.piece.end(), b.piece.begin(), b.piece.end());
}

const char* refusal_name(Refusal code) {
  switch (code) {
  case Refusal::bad_frame: return "bad_frame";
  case Refusal::unsupported_version: return "unsupported_version";
  case Refusal::unexpected_message: return "unexpected_message";
  case Refusal::unknown_model: return "unknown_model";
  case Refusal::too_many_sessions: return "too_many_sessions";
  case Refusal::idle_timeout: return "idle_timeout";
  case Refusal::shutting_down: return "shutting_down";
  case Refusal::internal: return "internal";
  case Refusal::unauthorized: return "unauthorized";
  case Refusal::tls_required: return "tls_required";
  }
  return "unknown";
}

MessageType message_type(const Message& message) {
  // The variant's alternatives are in MessageType order, starting at 1.
  return MessageType(message.index() + 1);
}
static_assert(std::variant_size_v<Message> == k_max_message_type);

std::array<std::uint8_t, k_chunk_fields_bytes> encode_chunk_fields(const Chunk& chunk) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(k_chunk_fields_bytes);
  ByteWriter w(bytes);
  w.put(chunk.chunk);
  w.put(chunk.level);
  w.put_zeros(3);
  w.put(chunk.total_bytes);
  w.put(chunk.offset);
  std::array<std::uint8_t, k_chunk_fields_bytes> fields{};
  std::copy(bytes.begin(), bytes.end(), fields.begin());
  return fields;
}

std::vector<std::uint8_t> encode(const Message& message) {
  std::vector<std::uint8_t> out;
  if (const Chunk* chunk = std::get_if<Chunk>(&message)) {
    // The same envelope a sender builds around a piece it does not copy.
    const auto fields = encode_chunk_fields(*chunk);
    const std::span<const std::uint8_t> pieces[] = {fields, chunk->piece};
    const FrameEnvelope envelope = make_envelope(MessageType::chunk, pieces);
    out.reserve(k_frame_overhead_bytes + fields.size() + chunk->piece.size());
    out.insert(out.end(), envelope.header.begin(), envelope.header.end());
    out.insert(out.end(), fields.begin(), fields.end());
    out.insert(out.end(), chunk->piece.begin(), chunk->piece.end());
    out.insert(out.end(), envelope.trailer.begin(), envelope.trailer.end());
    return out;
  }
  std::vector<std::uint8_t> payload;
  PayloadWriter w(payload);
  std::visit(
      [&](const auto& m) {
        if constexpr (!std::is_same_v<std::decay_t<decltype(m)>, Chunk>) encode_payload(m, w);
      },
      message);
  append_frame(message_type(message), payload, out);
  return out;
}

Result<Message> decode_message(const FrameView& frame) {
  PayloadReader r(frame.payload, frame.type);
  switch (frame.type) {
  case MessageType::hello: return decode_hello(r);
  case MessageType::welcome: return decode_welcome(r);
  case MessageType::list_models: return r.finish(ListModels{});
  case MessageType::model_list: return decode_model_list(r);
  case MessageType::open_model: return decode_open_model(r);
  case MessageType::model_info: return decode_model_info(r);
  case MessageType::view: return decode_view(r);
  case MessageType::chunk: return decode_chunk(r);
  case MessageType::cancel: return decode_cancel(r);
  case MessageType::error: return decode_error(r);
  case MessageType::bye: return decode_bye(r);
  case MessageType::view_done: return decode_view_done(r);
  case MessageType::dropped: return decode_dropped(r);
  case MessageType::model_info_packed: return decode_model_info_packed(frame.payload);
  }
  return make_error(ErrorCode::unknown_type, "unknown message type " + std::to_string(int(frame.type)));
}

} // namespace dp::protocol
