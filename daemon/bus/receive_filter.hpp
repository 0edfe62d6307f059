// A kernel filter on an LCM udpm receive socket: only the channels a process subscribes to wake it.
// Every udpm socket on a port receives every datagram sent to the port (the kernel has no idea of LCM
// channels), and LCM's receive thread wakes for each one only to find that nobody subscribed to most of them.
// In lockstep a period carries several messages on the robot bus and the process graph has several sockets on
// it: most of a juggling run's CPU went to such wake-ups. A classic BPF socket filter (SO_ATTACH_FILTER)
// matches the channel name in the packet and drops the rest in the kernel, before any thread is woken.
// The filter works on the socket only: other processes (a spy, a recorder) still see the whole bus.
#pragma once

#include <linux/filter.h>

#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

namespace juggler::bus {

//! Every channel (as an LCM subscription).
constexpr const char* kEveryChannel = ".*";

//! Whether `channel` can be matched in the kernel: a literal name (LCM's subscriptions are regexes: letters,
//! digits, '_', '-', '/' and '.' not before '*'), such a prefix followed by ".*", or ".*" itself.
bool kernel_matchable(const std::string& channel);

//! The classic BPF program for a UDP socket that passes LCM short messages (magic "LC02") whose channel is
//! one of `channels` (see kernel_matchable), every fragment of a large message ("LC03": only the first one
//! names its channel) when `fragments`, and drops everything else. Throws std::invalid_argument naming a
//! channel that is not kernel-matchable or longer than LCM's 63 bytes.
std::vector<sock_filter> lcm_channel_program(const std::vector<std::string>& channels, bool fragments = true);

//! The filter of one LCM instance's receive socket.
class ReceiveFilter {
 public:
  //! Makes `lcm`'s receive socket now (udpm makes it at the first subscription, with a self test) and finds
  //! it among the process's sockets bound to `url`'s port; then passes nothing until allow(). Construct it
  //! before any subscription on `lcm`. Inactive (everything passes, LCM filters as before) when `url` is not
  //! udpm, when the socket cannot be told apart (it existed already) or the kernel refuses the program;
  //! describe() says why.
  ReceiveFilter(lcm::LCM& lcm, const std::string& url);
  ReceiveFilter(const ReceiveFilter&) = delete;
  ReceiveFilter& operator=(const ReceiveFilter&) = delete;

  //! Lets `channel` through as well (call it before subscribing to it). A channel the kernel cannot match
  //! turns the filter off (everything passes).
  void allow(const std::string& channel);

  bool active() const { return fd_ >= 0 && inactive_reason_.empty(); }
  const std::vector<std::string>& channels() const { return channels_; }
  //! "kernel filter on port P: A, B" or "no kernel filter (reason)".
  std::string describe() const;

 private:
  void attach();
  void turn_off(const std::string& why);

  int fd_ = -1;
  int port_ = -1;
  std::vector<std::string> channels_;
  std::string inactive_reason_;
};

//! Byte offset of the UDP payload in what a socket filter sees (it starts at the UDP header).
constexpr unsigned kUdpPayloadOffset = 8;

}  // namespace juggler::bus
