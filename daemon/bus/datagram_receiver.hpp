// LCM messages read straight from a udpm port by the thread that handles them.
// LCM's udpm provider reads its socket on a receive thread of its own and hands each message to the thread
// that calls lcm_handle() through a pipe: two wake-ups a message, and on a status path two hand-overs. A
// message below 64 KB travels in one datagram ("LC02": magic, sequence number, channel, payload), so a
// process that waits for such messages on a hot path can read them itself from a socket of its own: one
// wake-up a message. Publishing stays with LCM; so does every message of several datagrams (fragments are
// not let through this socket's kernel filter, daemon/bus/receive_filter.hpp).
#pragma once

#include <lcm/lcm.h>

#include <cstdint>
#include <string>
#include <vector>

namespace juggler::bus {

class DatagramReceiver {
 public:
  //! Whether `url` (empty: $LCM_DEFAULT_URL, else LCM's default) is a udpm bus this can read.
  static bool supports(const std::string& url);
  //! A socket bound to `url`'s group and port as LCM's own (address reuse, the group joined, the kernel's
  //! arrival stamps, LCM's `recv_buf_size` when the URL names one), passing only `channels` (literal names,
  //! or kEveryChannel: every message of one datagram) in the kernel. Throws std::runtime_error naming what
  //! failed.
  DatagramReceiver(const std::string& url, std::vector<std::string> channels);
  ~DatagramReceiver();
  DatagramReceiver(const DatagramReceiver&) = delete;
  DatagramReceiver& operator=(const DatagramReceiver&) = delete;

  int fd() const { return fd_; }  //!< readable when a message is queued (poll it)
  //! Takes one queued message if there is one (never blocks): `rbuf` points into this object's buffer until
  //! the next read, and so does `channel` (one of the channels given, or with kEveryChannel the message's).
  //! False when none is queued. A datagram that is
  //! not one LCM message on those channels (with no kernel filter) is counted in bad() and skipped.
  bool read(lcm_recv_buf_t& rbuf, const char*& channel);
  long bad() const { return bad_; }
  const std::vector<std::string>& channels() const { return channels_; }
  //! "reads A, B itself on port P".
  std::string describe() const;

 private:
  int fd_ = -1;
  int port_ = -1;
  bool filtered_ = false;
  bool every_ = false;
  long bad_ = 0;
  std::vector<std::string> channels_;
  std::vector<std::uint8_t> buf_;
};

}  // namespace juggler::bus
