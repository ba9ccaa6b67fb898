// SPDX-License-Identifier: Apache-2.0
#pragma once

// Helpers of the libFuzzer targets: the fuzzer's bytes read as fields (short input reads as
// zeros, so every input means something), and an invariant check that aborts with a message.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace vsa::fuzz {

/// Reads little-endian fields from the fuzzer's bytes; past the end everything is zero.
class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const { return pos_ >= size_; }
  std::size_t remaining() const { return pos_ < size_ ? size_ - pos_ : 0; }
  std::uint8_t U8() { return pos_ < size_ ? data_[pos_++] : std::uint8_t{0}; }
  std::uint16_t U16() { return static_cast<std::uint16_t>(U8() | U8() << 8); }
  std::uint32_t U32() { return static_cast<std::uint32_t>(U16()) | static_cast<std::uint32_t>(U16()) << 16; }
  float F32() {
    const std::uint32_t bits = U32();
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  }
  /// Up to `n` bytes into `out` (the rest zero); returns how many were there.
  std::size_t Bytes(std::uint8_t* out, std::size_t n) {
    const std::size_t got = n < remaining() ? n : remaining();
    if (got > 0) std::memcpy(out, data_ + pos_, got);
    if (got < n) std::memset(out + got, 0, n - got);
    pos_ += got;
    return got;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// An invariant broke: say which, then abort (libFuzzer saves the input as a crash).
[[noreturn]] inline void Broken(const char* file, int line, const char* what) {
  std::fprintf(stderr, "%s:%d: invariant broken: %s\n", file, line, what);
  std::abort();
}

}  // namespace vsa::fuzz

#define VSA_FUZZ_CHECK(cond) \
  do {                       \
    if (!(cond)) ::vsa::fuzz::Broken(__FILE__, __LINE__, #cond); \
  } while (0)
