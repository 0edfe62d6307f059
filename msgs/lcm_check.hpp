// Checks that an LCM message's bytes hold what its counts and string lengths claim, before a generated
// decoder sees them. LCM 1.3.1's generated C++ decoders size arrays from the claimed counts before checking
// the bytes (a count of INT_MAX allocates and zero-fills gigabytes, then reads past the buffer) and copy
// INT_MIN - 1 bytes for a string length of INT_MIN: this walk, driven by the .lcm schema, allocates nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "msgs/lcm_schema.hpp"

namespace juggler::lcmtypes {

//! Immutable after construction: safe to share between threads.
class LengthChecker {
 public:
  explicit LengthChecker(const TypeRegistry& reg);
  //! "" when the message (fingerprint included) is exactly one message of a known type whose every count is
  //! >= 0, every string length >= 1 and everything fits the bytes; otherwise why not.
  std::string check(const void* data, size_t size) const;

 private:
  const TypeRegistry& reg_;
  std::map<int64_t, const StructDef*> by_hash_;
};

//! The checker of the project's message types as built into the binary (load_project_types()), loaded once;
//! nullptr (and a line on stderr) when they cannot be loaded.
const LengthChecker* project_length_checker();

}  // namespace juggler::lcmtypes
