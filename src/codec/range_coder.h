#pragma once
// Adaptive range coding for the mesh codec: a 32-bit range coder with carry propagation
// (the byte-oriented scheme of Subbotin / LZMA: 64-bit low, 32-bit range, one cached byte and
// a run of pending 0xFF bytes), adaptive binary models with 12-bit probabilities, adaptive
// frequency models for small alphabets, and a bucketed integer coder (exact magnitudes below 4,
// then exponent and one mantissa bit modelled, the other mantissa bits raw).
//
// The decoder never reads outside its span: bytes past the end read as 0 and are counted, so
// callers detect truncation with overrun() and bound their loops by it. Every arithmetic step
// is on unsigned integers, so corrupt input gives wrong symbols, never undefined behaviour.

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <span>
#include <vector>

namespace asperity::detail {

inline constexpr uint32_t kRangeTop = 1u << 24;

class RangeEncoder {
 public:
  /// Encodes the symbol [cum, cum + freq) of a distribution whose total T has the
  /// reciprocal `recip` = floor(2^32 / T): the range is split in units of
  /// floor(range * recip / 2^32) <= range / T, a multiplication where a division would sit on
  /// the decoder's serial dependency chain.
  void encode(uint32_t cum, uint32_t freq, uint32_t recip) {
    const auto r = static_cast<uint32_t>((static_cast<uint64_t>(range_) * recip) >> 32);
    low_ += static_cast<uint64_t>(r) * cum;
    range_ = r * freq;
    normalize();
  }
  /// Encodes `bit` with probability p0 / 4096 of a 0, then adapts p0.
  void encode_bit(uint16_t& p0, int bit) {
    const uint32_t bound = (range_ >> 12) * p0;
    if (bit == 0) {
      range_ = bound;
      p0 = static_cast<uint16_t>(p0 + ((4096 - p0) >> 5));
    } else {
      low_ += bound;
      range_ -= bound;
      p0 = static_cast<uint16_t>(p0 - (p0 >> 5));
    }
    normalize();
  }
  /// `count` (<= 24) equiprobable bits: in chunks of at most 8 bits, each coded as one of
  /// 2^chunk equiprobable symbols, most significant chunk first.
  void encode_raw(uint32_t value, int count) {
    while (count > 0) {
      const int chunk = count < 8 ? count : 8;
      count -= chunk;
      range_ >>= chunk;
      low_ += static_cast<uint64_t>(range_) * ((value >> count) & ((1u << chunk) - 1));
      normalize();
    }
  }
  /// Flushes and returns the bytes; the encoder is then spent.
  std::vector<uint8_t> finish() {
    for (int i = 0; i < 5; ++i) shift_low();
    return std::move(out_);
  }

 private:
  void normalize() {
    while (range_ < kRangeTop) {
      range_ <<= 8;
      shift_low();
    }
  }
  void shift_low() {
    if (static_cast<uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
      const auto carry = static_cast<uint8_t>(low_ >> 32);
      uint8_t byte = cache_;
      do {
        out_.push_back(static_cast<uint8_t>(byte + carry));
        byte = 0xFF;
      } while (--pending_ != 0);
      cache_ = static_cast<uint8_t>(low_ >> 24);
    }
    ++pending_;
    low_ = (low_ & 0x00FFFFFFu) << 8;
  }

  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t pending_ = 1;
  std::vector<uint8_t> out_;
};

class RangeDecoder {
 public:
  explicit RangeDecoder(std::span<const uint8_t> bytes) : bytes_(bytes) {
    next_byte();  // the encoder's first byte is always the initial cache, 0
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
  }
  /// Starts decoding a symbol of a distribution whose total has the reciprocal `recip` (see
  /// RangeEncoder::encode): returns the unit r = floor(range * recip / 2^32).
  /// The symbol [cum, cum + freq) is the last one with cum * that <= code(); finding it by
  /// comparing products instead of dividing code() by it keeps a second division off the
  /// decoder's serial dependency chain (same result: floor(code / r) >= c iff code >= r c).
  uint32_t scale(uint32_t recip) {
    step_ = static_cast<uint32_t>((static_cast<uint64_t>(range_) * recip) >> 32);
    return step_;
  }
  uint32_t code() const { return code_; }
  /// Consumes the symbol [cum, cum + freq) found after scale().
  void consume(uint32_t cum, uint32_t freq) {
    code_ -= step_ * cum;
    range_ = step_ * freq;
    normalize();
  }
  int decode_bit(uint16_t& p0) {
    const uint32_t bound = (range_ >> 12) * p0;
    int bit;
    if (code_ < bound) {
      range_ = bound;
      p0 = static_cast<uint16_t>(p0 + ((4096 - p0) >> 5));
      bit = 0;
    } else {
      code_ -= bound;
      range_ -= bound;
      p0 = static_cast<uint16_t>(p0 - (p0 >> 5));
      bit = 1;
    }
    normalize();
    return bit;
  }
  uint32_t decode_raw(int count) {
    uint32_t value = 0;
    while (count > 0) {
      const int chunk = count < 8 ? count : 8;
      count -= chunk;
      range_ >>= chunk;
      // code_ < 2^chunk range_ in a valid stream; clamp so corrupt input stays in range.
      const uint32_t v = std::min(code_ / range_, (1u << chunk) - 1);
      code_ -= v * range_;
      value = (value << chunk) | v;
      normalize();
    }
    return value;
  }
  /// True once the decoder has needed more than the flush bytes beyond the end: the stream
  /// is truncated or corrupt.
  bool overrun() const { return past_end_ > 4; }

 private:
  uint32_t next_byte() {
    if (pos_ < bytes_.size()) return bytes_[pos_++];
    ++past_end_;
    return 0;
  }
  void normalize() {
    while (range_ < kRangeTop) {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    }
  }

  std::span<const uint8_t> bytes_;
  size_t pos_ = 0;
  uint64_t past_end_ = 0;
  uint32_t code_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint32_t step_ = 1;
};

/// Adaptive binary model: probability of a 0 in 1/4096, adaptation rate 1/32.
struct BitModel {
  uint16_t p0 = 2048;
  void encode(RangeEncoder& enc, int bit) { enc.encode_bit(p0, bit); }
  int decode(RangeDecoder& dec) { return dec.decode_bit(p0); }
};

/// Adaptive frequency model over [0, n), n <= 64: counts start at 1, grow by 24 per use and
/// are halved when their total would pass 2^16 - 25 (so recent statistics weigh more).
class SymbolModel {
 public:
  explicit SymbolModel(int n = 2) : n_(static_cast<uint8_t>(n)), total_(static_cast<uint32_t>(n)) {
    for (int i = 0; i < n; ++i) freq_[static_cast<size_t>(i)] = 1;
  }
  int size() const { return n_; }
  void encode(RangeEncoder& enc, int s) {
    uint32_t cum = 0;
    for (int i = 0; i < s; ++i) cum += freq_[static_cast<size_t>(i)];
    enc.encode(cum, freq_[static_cast<size_t>(s)], recip_);
    update(s);
  }
  int decode(RangeDecoder& dec) {
    // r * (cum + freq) <= r * total <= range < 2^32: no overflow.
    const uint32_t r = dec.scale(recip_), code = dec.code();
    uint32_t cum = 0;
    int s = 0;
    const int last = n_ - 1;
    while (s < last && r * (cum + freq_[static_cast<size_t>(s)]) <= code) {
      cum += freq_[static_cast<size_t>(s)];
      ++s;
    }
    dec.consume(cum, freq_[static_cast<size_t>(s)]);
    update(s);
    return s;
  }

 private:
  void update(int s) {
    freq_[static_cast<size_t>(s)] =
        static_cast<uint16_t>(freq_[static_cast<size_t>(s)] + kIncrement);
    total_ += kIncrement;
    if (total_ > kLimit) {
      total_ = 0;
      for (int i = 0; i < n_; ++i) {
        uint16_t& f = freq_[static_cast<size_t>(i)];
        f = static_cast<uint16_t>((f + 1) / 2);
        total_ += f;
      }
    }
    recip_ = reciprocal(total_);
  }
  // floor(2^32 / total), for total >= 2 (a one-symbol model codes nothing; it gets the
  // largest value so that it stays harmless).
  static uint32_t reciprocal(uint32_t total) {
    return total < 2 ? 0xFFFFFFFFu : static_cast<uint32_t>((uint64_t{1} << 32) / total);
  }
  static constexpr uint32_t kIncrement = 24;
  // Halve before any count could pass 16 bits: the counts live inline as uint16, so that the
  // hundreds of context models of the geometry coder stay in the L1 cache.
  static constexpr uint32_t kLimit = 65535 - kIncrement;
  std::array<uint16_t, 64> freq_{};
  uint8_t n_;
  uint32_t total_;
  uint32_t recip_ = reciprocal(total_);
};

/// Signed integers in (-2^31, 2^31): magnitude bucket (adaptive, 64 symbols), sign (adaptive
/// bit), then the mantissa bits below the two leading ones (raw).
class IntModel {
 public:
  IntModel() : buckets_(kBuckets) {}
  /// `sign_context` in [0, 3) selects one of three sign models (a caller's guess of the sign).
  void encode(RangeEncoder& enc, int64_t value, int sign_context = 0) {
    const uint64_t m = static_cast<uint64_t>(value < 0 ? -value : value);
    if (m < 4) {
      buckets_.encode(enc, static_cast<int>(m));
    } else {
      const int e = 63 - std::countl_zero(m);  // m in [2^e, 2^(e+1)), e >= 2
      const int half = static_cast<int>((m >> (e - 1)) & 1u);
      buckets_.encode(enc, 4 + 2 * (e - 2) + half);
      enc.encode_raw(static_cast<uint32_t>(m & ((1u << (e - 1)) - 1)), e - 1);
    }
    if (m != 0) sign_[static_cast<size_t>(sign_context)].encode(enc, value < 0 ? 1 : 0);
  }
  int64_t decode(RangeDecoder& dec, int sign_context = 0) {
    const int b = buckets_.decode(dec);
    uint64_t m;
    if (b < 4) {
      m = static_cast<uint64_t>(b);
    } else {
      const int e = 2 + (b - 4) / 2;
      const uint64_t half = static_cast<uint64_t>((b - 4) & 1);
      m = (uint64_t{2} | half) << (e - 1);
      m |= dec.decode_raw(e - 1);
    }
    if (m == 0) return 0;
    const auto v = static_cast<int64_t>(m);
    return sign_[static_cast<size_t>(sign_context)].decode(dec) ? -v : v;
  }

 private:
  // Buckets 4 + 2 (e - 2) + half for e up to 25 keep the raw part within encode_raw's 24 bits;
  // magnitudes up to 2^26 cover every residual of a 24-bit grid.
  static constexpr int kBuckets = 4 + 2 * 24;
  SymbolModel buckets_;
  std::array<BitModel, 3> sign_{};
};

}  // namespace asperity::detail
