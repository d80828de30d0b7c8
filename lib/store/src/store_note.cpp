// The note section after the last payload (store_note.hpp).
#include <dp/bytes.hpp>
#include <dp/store_note.hpp>

#include <cstring>

namespace dp {
namespace {

constexpr char k_note_magic[8] = {'D', 'P', 'S', 'N', 'O', 'T', 'E', '\0'};

} // namespace

Result<std::vector<std::uint8_t>> encode_store_note(std::string_view text) {
  if (text.empty() || text.size() > k_store_note_max_bytes)
    return make_error(ErrorCode::invalid_argument, "store note of " + std::to_string(text.size()) + " bytes (1 to " +
                                                       std::to_string(k_store_note_max_bytes) + " allowed)");
  std::vector<std::uint8_t> out;
  out.reserve(text.size() + k_store_note_overhead);
  ByteWriter w(out);
  for (char c : k_note_magic) w.put(std::uint8_t(c));
  w.put(k_store_note_version);
  w.put(std::uint32_t(text.size()));
  w.put_bytes(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  w.put(checksum64(out));
  return out;
}

Result<std::string> decode_store_note(std::span<const std::uint8_t> bytes, const std::string& source) {
  auto err = [&](ErrorCode code, const std::string& what) { return make_error(code, source + ": note: " + what); };
  if (bytes.size() < 8 || std::memcmp(bytes.data(), k_note_magic, 8) != 0)
    return err(ErrorCode::corrupt, std::to_string(bytes.size()) + " bytes after the last payload that are not a note section");
  if (bytes.size() < 16) return err(ErrorCode::truncated, "section ends inside its head");
  std::uint32_t version = 0, length = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&length, bytes.data() + 12, 4);
  if (version != k_store_note_version)
    return err(ErrorCode::unsupported_version, "section version " + std::to_string(version) + ", this build reads " +
                                                   std::to_string(k_store_note_version));
  if (length == 0 || length > k_store_note_max_bytes)
    return err(ErrorCode::out_of_range, "text length " + std::to_string(length) + " outside 1.." +
                                            std::to_string(k_store_note_max_bytes));
  if (bytes.size() != std::size_t(length) + k_store_note_overhead)
    return err(bytes.size() < std::size_t(length) + k_store_note_overhead ? ErrorCode::truncated : ErrorCode::corrupt,
               "section is " + std::to_string(bytes.size()) + " bytes, its length says " +
                   std::to_string(std::size_t(length) + k_store_note_overhead));
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + 16 + length, 8);
  if (checksum64(bytes.subspan(0, 16 + std::size_t(length))) != stored)
    return err(ErrorCode::checksum_mismatch, "checksum mismatch (the note is damaged)");
  return std::string(reinterpret_cast<const char*>(bytes.data() + 16), length);
}

} // namespace dp
