// The fuzzer's bytes as a stream of choices (libFuzzer mutates them; an exhausted stream reads zeros).
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace dcuprl::fuzz {

class FuzzInput {
 public:
  FuzzInput(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  uint32_t u32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | byte();
    return v;
  }
  double real() {  // any bit pattern: NaN, infinities and denormals included
    uint64_t bits = (static_cast<uint64_t>(u32()) << 32) | u32();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  std::string text(size_t max_length) {
    std::string s;
    for (size_t n = byte() % (max_length + 1); n > 0; --n) s.push_back(static_cast<char>(byte()));
    return s;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t at_ = 0;
};

}  // namespace dcuprl::fuzz
