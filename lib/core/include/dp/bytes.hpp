// Little-endian byte serialisation with bounds checks, and a 64-bit checksum.
// ByteReader never reads past the span it was given: every get reports
// failure instead, and the reader stays failed.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace dp {

static_assert(std::endian::native == std::endian::little,
              "dpstream's formats are little-endian and this build assumes a little-endian host");

// XXH3-64 of the bytes. Stable across platforms and versions (it is part of the formats).
std::uint64_t checksum64(std::span<const std::uint8_t> bytes);
// checksum64 of the concatenation of the pieces, without concatenating them
// (a frame header, a payload slice of a memory map and a trailer, say).
std::uint64_t checksum64_pieces(std::span<const std::span<const std::uint8_t>> pieces);

// LEB128 varints: 7 bits a byte, low bits first, the high bit set on every
// byte but the last.
inline void put_varint(std::uint64_t v, std::vector<std::uint8_t>& out) {
  while (v >= 0x80) out.push_back(std::uint8_t(v | 0x80)), v >>= 7;
  out.push_back(std::uint8_t(v));
}

// The varint at bytes[pos], advancing pos past it. False when it runs past the
// end, holds more than 32 bits (at most 5 bytes), or is longer than its
// shortest encoding (so every value has exactly one).
inline bool get_varint(std::span<const std::uint8_t> bytes, std::size_t& pos, std::uint32_t& v) {
  std::uint64_t value = 0;
  for (int shift = 0; shift < 35; shift += 7) {
    if (pos >= bytes.size()) return false;
    const std::uint8_t b = bytes[pos++];
    value |= std::uint64_t(b & 0x7f) << shift;
    if (!(b & 0x80)) {
      if ((b == 0 && shift > 0) || value > 0xffffffffu) return false;
      v = std::uint32_t(value);
      return true;
    }
  }
  return false;
}

class ByteWriter {
public:
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  template <class T>
  void put(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    out_.insert(out_.end(), p, p + sizeof(T));
  }
  void put_bytes(std::span<const std::uint8_t> bytes) { out_.insert(out_.end(), bytes.begin(), bytes.end()); }
  // Exactly `width` bytes: the string truncated or zero-padded.
  void put_fixed_string(std::string_view s, std::size_t width) {
    for (std::size_t i = 0; i < width; ++i) out_.push_back(i < s.size() ? std::uint8_t(s[i]) : 0);
  }
  void put_zeros(std::size_t n) { out_.insert(out_.end(), n, 0); }
  std::size_t size() const { return out_.size(); }

private:
  std::vector<std::uint8_t>& out_;
};

class ByteReader {
public:
  explicit ByteReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  template <class T>
  bool get(T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (failed_ || bytes_.size() - pos_ < sizeof(T)) return fail();
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool get_bytes(std::size_t n, std::span<const std::uint8_t>& out) {
    if (failed_ || bytes_.size() - pos_ < n) return fail();
    out = bytes_.subspan(pos_, n);
    pos_ += n;
    return true;
  }
  // A NUL-padded fixed-width string, up to its first NUL.
  bool get_fixed_string(std::size_t width, std::string& out) {
    std::span<const std::uint8_t> raw;
    if (!get_bytes(width, raw)) return false;
    std::size_t n = 0;
    while (n < width && raw[n] != 0) ++n;
    out.assign(reinterpret_cast<const char*>(raw.data()), n);
    return true;
  }
  bool skip(std::size_t n) {
    if (failed_ || bytes_.size() - pos_ < n) return fail();
    pos_ += n;
    return true;
  }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  bool failed() const { return failed_; }

private:
  bool fail() {
    failed_ = true;
    return false;
  }
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  bool failed_ = false;
};

} // namespace dp
