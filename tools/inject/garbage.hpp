// Malformed LCM messages for fault injection (juggler-inject): for every project channel, bytes that a
// robust receiver must refuse. Seeded and pure: the same seed gives the same messages. No LCM instance here.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace juggler::inject {

//! What is wrong with a message.
enum class Flaw : int {
  kRandomBytes = 0,   //!< random length, random content
  kWrongFingerprint,  //!< a valid message of the channel's type under another type's (or a random)
                      //!< fingerprint
  kTruncated,         //!< a valid message cut short
  kNonFinite,         //!< a valid type with NaN or Inf in a value its receiver reads
  kOutOfRange,  //!< a valid type with a value out of range (negative utime, beyond the joint ranges, ...)
  kWrongSizes,  //!< an array count (or string length) that does not match the bytes, or trailing bytes
};
constexpr int kNumFlaws = 6;

//! Human-readable name of a flaw.
const char* to_string(Flaw f);

//! Every channel of the project (CAMERA_front/left/right for the camera rig of configs/perception.yaml).
std::vector<std::string> project_channels();

//! Makes malformed messages.
class GarbageMaker {
 public:
  explicit GarbageMaker(std::uint64_t seed) : rng_(seed) {}
  //! Bytes with `flaw` for `channel` (an unknown channel gets random bytes).
  std::vector<std::uint8_t> make(const std::string& channel, Flaw flaw);
  //! A random flaw.
  Flaw any_flaw();

 private:
  std::vector<std::uint8_t> random_bytes();
  std::vector<std::uint8_t> valid(const std::string& channel);  // a plausible, well-formed message
  std::vector<std::uint8_t> bad_values(const std::string& channel, bool non_finite);
  std::vector<std::uint8_t> wrong_sizes(const std::string& channel);
  double bad_double(bool non_finite);
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }

  std::mt19937_64 rng_;
};

}  // namespace juggler::inject
