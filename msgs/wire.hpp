// Integers as LCM puts them on the wire and in its log files: big-endian. For the checks that read a field or
// a count from raw bytes before a generated decoder is trusted with them.
#pragma once

#include <cstdint>

namespace juggler::msgs {

//! The `n`-byte (n <= 8) big-endian unsigned integer at `p`.
inline std::uint64_t read_big_endian(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}
inline std::int64_t read_be64(const std::uint8_t* p) {
  return static_cast<std::int64_t>(read_big_endian(p, 8));
}
inline std::int32_t read_be32(const std::uint8_t* p) {
  return static_cast<std::int32_t>(read_big_endian(p, 4));
}

}  // namespace juggler::msgs
