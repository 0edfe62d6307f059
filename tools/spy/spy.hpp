// The bus model behind juggler-spy: per-channel statistics, type identification and decoded last message.
#pragma once

#include <lcm/lcm-cpp.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "msgs/lcm_schema.hpp"
#include "tools/lcmtypes/channel_stats.hpp"
#include "tools/lcmtypes/lcm_decode.hpp"

namespace juggler::tools {

//! What the spy knows about one channel.
struct ChannelView {
  lcmtypes::ChannelStats stats;
  int64_t fingerprint = 0;
  std::string type;           //!< full type name, "?" when the fingerprint is unknown
  int64_t decoded = 0;        //!< messages decoded without error
  int64_t decode_errors = 0;  //!< messages of a known type that failed to decode
  std::string last_error;
  std::vector<uint8_t> last_bytes;  //!< newest message, raw
};

//! Subscribes to every channel and keeps a ChannelView per channel.
class Spy {
 public:
  //! `decode_limit_bytes`: messages larger than this are decoded at most once per second.
  Spy(lcm::LCM& lcm, const lcmtypes::TypeRegistry& reg, size_t decode_limit_bytes = 65536);

  //! Channels seen so far, sorted by name.
  const std::map<std::string, ChannelView>& channels() const { return channels_; }
  //! The newest message of `channel` decoded (arrays cut to `max_array`); null if none or unknown type.
  lcmtypes::Json decode_last(const std::string& channel, size_t max_array) const;
  //! JSON snapshot: {"seconds":..,"channels":[{channel,type,fingerprint,count,rate_hz,...}]}.
  nlohmann::json snapshot(double now_s, double elapsed_s) const;
  //! The channel table as text lines for a terminal `width` columns wide.
  std::vector<std::string> table(double now_s, int width) const;

 private:
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  const lcmtypes::TypeRegistry& reg_;
  size_t decode_limit_bytes_;
  std::map<std::string, ChannelView> channels_;
  std::map<std::string, double> last_decode_s_;
};

//! Decoded fields as compact lines: one member per line, arrays of numbers inline ("key: [1, 2, 3]").
std::vector<std::string> field_lines(const lcmtypes::Json& value);

//! Wall clock [s] (monotonic).
double now_seconds();

}  // namespace juggler::tools
