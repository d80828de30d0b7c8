// An adaptive binary range coder (the LZMA scheme: 32-bit range, carry
// propagation through a cached byte; 15-bit probabilities, each the mean of
// a fast and a slow adaptive estimate) and a signed
// integer binarisation on top of it, used by the dpq codec.
//
// The decoder never reads outside its input: past the end it feeds zero bytes
// and records an overrun, which the caller turns into an error. An encoder
// that wrote N bytes is matched by a decoder that consumed exactly N, so
// "consumed == size" is checked after decoding.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace dp::detail {

inline constexpr int k_prob_bits = 15;
inline constexpr std::uint32_t k_prob_one = 1u << k_prob_bits;
inline constexpr std::uint32_t k_range_top = 1u << 24;

// Adaptation rates (shifts) of the two estimates below. A chunk codes a few
// hundred to a few hundred thousand values per model, and a fast estimate
// follows the runs that sparse chunks have (measured on the simplified
// teapot: 4% smaller than one estimate at shift 5, dense grids 5% smaller).
inline constexpr int k_fast_shift = 2;
inline constexpr int k_slow_shift = 5;

// Probability of a 0 bit in units of 2^-15. The updates keep both estimates
// within [3, 2^15 - 3], so a coded bit never gets a zero-width range.
struct BitModel {
  std::uint16_t fast = k_prob_one / 2, slow = k_prob_one / 2;
  std::uint32_t p() const { return (std::uint32_t(fast) + slow) >> 1; }
  void update(int bit) {
    const std::uint16_t fast0 = std::uint16_t(fast + ((k_prob_one - fast) >> k_fast_shift));
    const std::uint16_t slow0 = std::uint16_t(slow + ((k_prob_one - slow) >> k_slow_shift));
    const std::uint16_t fast1 = std::uint16_t(fast - (fast >> k_fast_shift));
    const std::uint16_t slow1 = std::uint16_t(slow - (slow >> k_slow_shift));
    fast = bit ? fast1 : fast0;
    slow = bit ? slow1 : slow0;
  }
};

class RangeEncoder {
public:
  explicit RangeEncoder(std::vector<std::uint8_t>& out) : out_(out) {}

  void encode(BitModel& m, int bit) {
    const std::uint32_t bound = (range_ >> k_prob_bits) * m.p();
    m.update(bit);
    // Selects, not a branch on the bit (as in the decoder).
    const std::uint32_t take = 0u - std::uint32_t(bit != 0);
    low_ += bound & take;
    range_ = (bound & ~take) | ((range_ - bound) & take);
    while (range_ < k_range_top) {
      range_ <<= 8;
      shift_low();
    }
  }

  // Equiprobable bits, most significant first (count <= 31).
  void encode_direct(std::uint32_t value, int count) {
    for (int i = count - 1; i >= 0; --i) {
      range_ >>= 1;
      if ((value >> i) & 1u) low_ += range_;
      while (range_ < k_range_top) {
        range_ <<= 8;
        shift_low();
      }
    }
  }

  void finish() {
    for (int i = 0; i < 5; ++i) shift_low();
  }

private:
  void shift_low() {
    if (std::uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
      const std::uint8_t carry = std::uint8_t(low_ >> 32);
      std::uint8_t byte = cache_;
      do {
        out_.push_back(std::uint8_t(byte + carry));
        byte = 0xFF;
      } while (--cache_size_ != 0);
      cache_ = std::uint8_t(low_ >> 24);
    }
    ++cache_size_;
    low_ = (low_ & 0x00FFFFFFu) << 8;
  }

  std::vector<std::uint8_t>& out_;
  std::uint64_t low_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint8_t cache_ = 0;
  std::uint64_t cache_size_ = 1;
};

class RangeDecoder {
public:
  explicit RangeDecoder(std::span<const std::uint8_t> in) : in_(in) {
    for (int i = 0; i < 5; ++i) code_ = (code_ << 8) | next_byte();
  }

  // Branch-free: a decision is as likely as its probability says, so a
  // branch on it mispredicts often; selects cost less.
  int decode(BitModel& m) {
    const std::uint32_t bound = (range_ >> k_prob_bits) * m.p();
    const int bit = code_ >= bound ? 1 : 0;
    const std::uint32_t take = 0u - std::uint32_t(bit);
    code_ -= bound & take;
    range_ = (bound & ~take) | ((range_ - bound) & take);
    m.update(bit);
    normalize();
    return bit;
  }

  std::uint32_t decode_direct(int count) {
    std::uint32_t value = 0;
    for (int i = 0; i < count; ++i) {
      range_ >>= 1;
      const std::uint32_t bit = code_ >= range_ ? 1u : 0u;
      code_ -= range_ & (0u - bit);
      value = (value << 1) | bit;
      normalize();
    }
    return value;
  }

  // Bytes consumed so far, overrun included.
  std::size_t consumed() const { return pos_; }
  bool overrun() const { return pos_ > in_.size(); }

private:
  std::uint32_t next_byte() {
    const std::uint32_t b = pos_ < in_.size() ? in_[pos_] : 0u;
    ++pos_;
    return b;
  }
  void normalize() {
    while (range_ < k_range_top) {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    }
  }

  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  std::uint32_t code_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
};

// Adaptive models for one stream of signed integers. The caller picks one of
// k_int_contexts contexts per value from values both sides already know; the
// zero flag and the sign are modelled per context, the Elias-gamma length
// bits once (per context they learn too slowly on sparse chunks), the leading
// mantissa bit per length.
inline constexpr int k_int_contexts = 5;

struct IntModel {
  static constexpr int k_max_bits = 31; // magnitudes have at most 30 bits: |value| < 2^30
  std::array<BitModel, k_int_contexts> zero;
  std::array<BitModel, k_int_contexts> sign;
  std::array<BitModel, k_max_bits> length;
  std::array<BitModel, k_max_bits> first_mantissa;
};

// |value| < 2^30 (callers clamp their residuals to k_max_residual); 0 <= ctx < k_int_contexts.
inline void encode_int(RangeEncoder& rc, IntModel& m, int ctx, std::int32_t value) {
  rc.encode(m.zero[ctx], value == 0 ? 0 : 1);
  if (value == 0) return;
  rc.encode(m.sign[ctx], value < 0 ? 1 : 0);
  // |value| >= 1; code |value| as gamma: bit length n (unary), then n-1 bits.
  const std::uint32_t mag = value < 0 ? std::uint32_t(0) - std::uint32_t(value) : std::uint32_t(value);
  const int n = std::bit_width(mag);
  for (int i = 1; i < n; ++i) rc.encode(m.length[i - 1], 1);
  rc.encode(m.length[n - 1], 0);
  if (n >= 2) {
    rc.encode(m.first_mantissa[n - 1], int((mag >> (n - 2)) & 1u));
    if (n >= 3) rc.encode_direct(mag & ((1u << (n - 2)) - 1u), n - 2);
  }
}

// False when the stream encodes a magnitude this coder could not have written.
inline bool decode_int(RangeDecoder& rc, IntModel& m, int ctx, std::int32_t& value) {
  if (rc.decode(m.zero[ctx]) == 0) {
    value = 0;
    return true;
  }
  const int negative = rc.decode(m.sign[ctx]);
  int n = 1;
  while (n < IntModel::k_max_bits && rc.decode(m.length[n - 1]) == 1) ++n;
  if (n >= IntModel::k_max_bits) return false;
  std::uint32_t mag = 1;
  if (n >= 2) {
    mag = (mag << 1) | std::uint32_t(rc.decode(m.first_mantissa[n - 1]));
    if (n >= 3) mag = (mag << (n - 2)) | rc.decode_direct(n - 2);
  }
  value = negative ? -std::int32_t(mag) : std::int32_t(mag);
  return true;
}

} // namespace dp::detail
