#include "daemon/bus/datagram_receiver.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "daemon/bus/receive_filter.hpp"
#include "daemon/common/lcm_url.hpp"

namespace juggler::bus {
namespace {

constexpr std::size_t kShortHeader = 8;      // "LC02", sequence number
constexpr std::size_t kMaxDatagram = 65536;  // one UDP datagram at most
constexpr std::size_t kMaxChannel = 63;      // LCM_MAX_CHANNEL_NAME_LENGTH

std::string resolved(const std::string& url) { return url.empty() ? lcm_url::default_url() : url; }

// The multicast group of a udpm URL: udpm://GROUP[:PORT][?options].
std::string group_of(const std::string& url) {
  const std::string rest = url.substr(7);
  const std::string group = rest.substr(0, rest.find_first_of(":?"));
  return group.empty() ? lcm_url::kGroup : group;
}

// LCM's recv_buf_size option, 0 when the URL names none.
int receive_buffer_of(const std::string& url) {
  const auto at = url.find("recv_buf_size=");
  if (at == std::string::npos) return 0;
  return std::atoi(url.c_str() + at + 14);
}

[[noreturn]] void fail(const std::string& what, const std::string& url) {
  throw std::runtime_error(what + " for '" + url + "': " + std::strerror(errno));
}

}  // namespace

bool DatagramReceiver::supports(const std::string& url) {
  const std::string u = resolved(url);
  in_addr group{};
  return lcm_url::udpm_port(u) > 0 && inet_aton(group_of(u).c_str(), &group) != 0;
}

DatagramReceiver::DatagramReceiver(const std::string& url, std::vector<std::string> channels)
    : every_(std::find(channels.begin(), channels.end(), kEveryChannel) != channels.end()),
      channels_(std::move(channels)),
      buf_(kMaxDatagram + 1) {
  const std::string u = resolved(url);
  if (!supports(u)) throw std::runtime_error("not a udpm URL with a group and a port: '" + u + "'");
  port_ = lcm_url::udpm_port(u);
  in_addr group{};
  inet_aton(group_of(u).c_str(), &group);
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail("socket", u);
  const int one = 1;
  if (setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) fail("SO_REUSEADDR", u);
  setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMP, &one, sizeof one);  // the arrival stamp, as LCM's recv_utime
  if (const int bytes = receive_buffer_of(u); bytes > 0)
    setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
  // The filter before the bind: nothing else reaches the queue, not even for a moment.
  auto prog = lcm_channel_program(channels_, false);
  sock_fprog fprog{static_cast<unsigned short>(prog.size()), prog.data()};
  filtered_ = setsockopt(fd_, SOL_SOCKET, SO_ATTACH_FILTER, &fprog, sizeof fprog) == 0;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr = group;
  addr.sin_port = htons(static_cast<uint16_t>(port_));
  if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) fail("bind", u);
  ip_mreq mreq{};
  mreq.imr_multiaddr = group;
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0) fail("joining the group", u);
}

DatagramReceiver::~DatagramReceiver() {
  if (fd_ >= 0) close(fd_);
}

bool DatagramReceiver::read(lcm_recv_buf_t& rbuf, const char*& channel) {
  while (true) {
    iovec vec{buf_.data(), kMaxDatagram};
    alignas(cmsghdr) char control[64];
    msghdr msg{};
    msg.msg_iov = &vec;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = recvmsg(fd_, &msg, 0);
    if (n < 0) return false;  // EAGAIN: nothing queued (or an error: nothing to read either)
    int64_t utime = -1;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMP) {
        timeval tv{};
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        utime = static_cast<int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
      }
    // Checked here too: without the kernel's filter anything on the port arrives.
    const auto size = static_cast<std::size_t>(n);
    buf_[size] = 0;  // a channel name that runs to the end still ends
    const char* name = reinterpret_cast<const char*>(buf_.data() + kShortHeader);
    const bool lcm = size > kShortHeader && std::memcmp(buf_.data(), "LC02", 4) == 0;
    const auto it = lcm ? std::find(channels_.begin(), channels_.end(), name) : channels_.end();
    const std::size_t length = std::strlen(name), offset = kShortHeader + length + 1;
    if (!lcm || (it == channels_.end() && !every_) || offset > size || length == 0 || length > kMaxChannel) {
      ++bad_;
      continue;
    }
    channel = it != channels_.end() ? it->c_str() : name;
    rbuf.data = buf_.data() + offset;
    rbuf.data_size = static_cast<uint32_t>(size - offset);
    rbuf.recv_utime = utime;
    rbuf.lcm = nullptr;
    return true;
  }
}

std::string DatagramReceiver::describe() const {
  std::string s = "reads";
  for (std::size_t i = 0; i < channels_.size(); ++i) s += (i ? ", " : " ") + channels_[i];
  return s + " itself on port " + std::to_string(port_) +
         (filtered_ ? " (kernel filter)" : " (no kernel filter)");
}

}  // namespace juggler::bus
