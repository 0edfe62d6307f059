// Generic decoding of LCM-encoded bytes to JSON, driven by a TypeRegistry (no generated code needed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "msgs/lcm_schema.hpp"

namespace juggler::lcmtypes {

//! Decoded values keep the members in declaration order.
using Json = nlohmann::ordered_json;

//! Bytes that do not decode as the type; what() names the member path and the byte offset.
class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! How much to keep of large arrays (display): the first `max_array` elements of each array dimension.
struct DecodeOptions {
  size_t max_array = std::numeric_limits<size_t>::max();  //!< elements kept per array level
};

//! Result of decoding one whole message (fingerprint first).
struct DecodedMessage {
  const StructDef* type = nullptr;  //!< nullptr when the fingerprint is unknown
  int64_t fingerprint = 0;
  Json value;  //!< the fields (null when the type is unknown)
};

//! Decodes a message body without its 8-byte fingerprint; returns bytes consumed. Throws DecodeError.
size_t decode_struct(const TypeRegistry& reg, const StructDef& def, const uint8_t* data, size_t size,
                     Json& out, const DecodeOptions& opt = {});

//! Decodes a full message: looks up the fingerprint, decodes, and requires every byte to be consumed.
//! Unknown fingerprint gives type == nullptr; truncated or malformed bytes throw DecodeError.
DecodedMessage decode_message(const TypeRegistry& reg, const void* data, size_t size,
                              const DecodeOptions& opt = {});

//! Reads the big-endian fingerprint at the start of a message; throws DecodeError when shorter than 8 bytes.
int64_t read_fingerprint(const void* data, size_t size);

}  // namespace juggler::lcmtypes
