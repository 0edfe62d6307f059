// LCM subscriptions that never let a malformed message through or crash the process.
// LCM 1.3.1's generated decoders size arrays and strings from the claimed counts before checking the bytes
// (a negative count throws std::length_error or std::bad_alloc inside lcm.handle(), a count of INT_MAX
// zero-fills gigabytes, a string length of INT_MIN reads 2 GB past the buffer). Here every message is checked
// for its fingerprint, its counts and string lengths are walked against the msgs/*.lcm schema, it is decoded
// inside try/catch and must consume the whole buffer; what fails is counted with its reason and dropped.
#pragma once

#include <lcm/lcm_coretypes.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <list>
#include <string>
#include <vector>

#include "daemon/bus/receive_filter.hpp"
#include "msgs/lcm_check.hpp"  // the schema built in

namespace juggler::bus {

//! Decodes `rbuf` into `out`. Returns "" on success, else why the message was rejected.
template <class Msg>
std::string decode_checked(const lcm::ReceiveBuffer* rbuf, Msg& out) {
  if (rbuf->data_size < 8)
    return "shorter than a fingerprint (" + std::to_string(rbuf->data_size) + " bytes)";
  int64_t hash = 0;
  if (__int64_t_decode_array(rbuf->data, 0, 8, &hash, 1) != 8) return "unreadable fingerprint";
  if (hash != Msg::getHash()) return "wrong fingerprint for " + std::string(Msg::getTypeName());
  // Counts and string lengths walked against the schema first (msgs/lcm_check.hpp): the generated
  // decoder would allocate gigabytes for a count of INT_MAX and read past the buffer for a length of INT_MIN.
  const auto* lengths = lcmtypes::project_length_checker();
  if (!lengths) return "no message schema to check " + std::string(Msg::getTypeName()) + " against";
  std::string bad = lengths->check(rbuf->data, rbuf->data_size);
  if (!bad.empty()) return bad;
  try {
    const int n = out.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size));
    if (n < 0) return "truncated or inconsistent " + std::string(Msg::getTypeName());
    if (static_cast<uint32_t>(n) != rbuf->data_size)
      return std::to_string(rbuf->data_size - n) + " trailing bytes after " + Msg::getTypeName();
  } catch (const std::exception& e) {
    return std::string("impossible sizes in ") + Msg::getTypeName() + " (" + e.what() + ")";
  }
  return "";
}

//! Owns checked subscriptions on one LCM instance and counts what they rejected.
class CheckedSubscriptions {
 public:
  //! With `filter` (on `lcm`'s receive socket), each channel added is let through by the kernel too.
  explicit CheckedSubscriptions(lcm::LCM& lcm, ReceiveFilter* filter = nullptr)
      : lcm_(lcm), filter_(filter) {}
  CheckedSubscriptions(const CheckedSubscriptions&) = delete;
  CheckedSubscriptions& operator=(const CheckedSubscriptions&) = delete;

  //! Calls `handler(msg, channel)` for each well-formed `Msg` on `channel` (a regex, as LCM's).
  template <class Msg>
  lcm::Subscription* add(const std::string& channel,
                         std::function<void(const Msg&, const std::string&)> handler,
                         int queue_capacity = 0) {
    entries_.push_back(Entry{channel, queue_capacity, 0,
                             [this, handler](const lcm::ReceiveBuffer* rbuf, const std::string& ch) {
                               Msg msg;
                               const std::string why = decode_checked(rbuf, msg);
                               if (!why.empty()) {
                                 ++rejected_;
                                 last_rejection_ = ch + ": " + why;
                                 return;
                               }
                               handler(msg, ch);
                             }});
    channels_.push_back(channel);
    if (dispatch_only_) return nullptr;
    if (filter_) filter_->allow(channel);
    auto* sub = lcm_.subscribe(channel, &Entry::handle, &entries_.back());
    if (sub && queue_capacity > 0) sub->setQueueCapacity(queue_capacity);
    return sub;
  }

  //! From now on add() subscribes nothing through LCM: the messages are read elsewhere (a DatagramReceiver on
  //! the channels()) and handed over by dispatch().
  void set_dispatch_only() { dispatch_only_ = true; }
  //! Starts a burst: what was read at one wake-up.
  void begin_burst() {
    for (auto& e : entries_) e.in_burst = 0;
  }
  //! Hands a message read elsewhere to the handler of its channel (an exact name), checked as through LCM.
  //! `bounded`: as LCM's queue would while its handler is busy, a channel added with a queue capacity takes
  //! that many of a burst and drops the rest (not in lockstep: there nothing queues up, and what a handler
  //! sends can bring the next message into the same burst). False when dropped or no handler has that
  //! channel.
  bool dispatch(const std::string& channel, const lcm::ReceiveBuffer* rbuf, bool bounded) {
    for (auto& e : entries_) {
      if (e.channel != channel) continue;
      if (bounded && e.capacity > 0 && e.in_burst >= e.capacity) return false;
      ++e.in_burst;
      e.f(rbuf, channel);
      return true;
    }
    return false;
  }

  long rejected() const { return rejected_; }                             //!< malformed messages dropped
  const std::vector<std::string>& channels() const { return channels_; }  //!< subscribed, in order
  const std::string& last_rejection() const { return last_rejection_; }   //!< "<channel>: <reason>"

 private:
  struct Entry {
    std::string channel;
    int capacity, in_burst;
    std::function<void(const lcm::ReceiveBuffer*, const std::string&)> f;
    void handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel) { f(rbuf, channel); }
  };
  lcm::LCM& lcm_;
  ReceiveFilter* filter_;
  bool dispatch_only_ = false;
  std::list<Entry> entries_;  // stable addresses for LCM's handler pointers
  std::vector<std::string> channels_;
  long rejected_ = 0;
  std::string last_rejection_;
};

}  // namespace juggler::bus
