#include "daemon/bus/receive_filter.hpp"

#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <stdexcept>

#include "daemon/common/lcm_url.hpp"

namespace juggler::bus {
namespace {

constexpr uint32_t kShortMagic = 0x4c433032;     // "LC02": a message in one datagram
constexpr uint32_t kFragmentMagic = 0x4c433033;  // "LC03": a fragment of a large message
constexpr unsigned kShortHeader = 8;             // magic, sequence number; then the channel, NUL-terminated
constexpr std::size_t kMaxChannel = 63;          // LCM_MAX_CHANNEL_NAME_LENGTH
constexpr uint32_t kPass = 0xffffffffu;          // keep the whole datagram

sock_filter stmt(uint16_t code, uint32_t k) { return BPF_STMT(code, k); }
sock_filter jump(uint16_t code, uint32_t k, uint8_t jt, uint8_t jf) { return BPF_JUMP(code, k, jt, jf); }

bool name_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
         c == '/';
}

// The bytes a packet's channel field must start with: the name and its NUL, or a prefix alone.
std::string match_bytes(const std::string& channel) {
  const bool prefix = channel.size() >= 2 && channel.compare(channel.size() - 2, 2, ".*") == 0;
  std::string name = prefix ? channel.substr(0, channel.size() - 2) : channel;
  if (name.empty() || !std::all_of(name.begin(), name.end(), name_char)) return {};
  return prefix ? name : name + '\0';
}

// [8-bit jump offsets]: one block a channel, each no longer than 3 + 2 * 64 / 2 instructions.
void append_block(std::vector<sock_filter>& prog, const std::string& bytes) {
  std::vector<sock_filter> block;
  const unsigned start = kUdpPayloadOffset + kShortHeader;
  // A load past the end would end the program with "drop": check the length before loading anything.
  block.push_back(stmt(BPF_LD | BPF_W | BPF_LEN, 0));
  block.push_back(jump(BPF_JMP | BPF_JGE | BPF_K, start + static_cast<uint32_t>(bytes.size()), 0, 0));
  std::size_t i = 0;
  while (i < bytes.size()) {
    const std::size_t left = bytes.size() - i;
    const std::size_t n = left >= 4 ? 4 : left >= 2 ? 2 : 1;
    uint32_t value = 0;
    for (std::size_t b = 0; b < n; ++b) value = (value << 8) | static_cast<unsigned char>(bytes[i + b]);
    const uint16_t size = n == 4 ? BPF_W : n == 2 ? BPF_H : BPF_B;
    block.push_back(stmt(BPF_LD | size | BPF_ABS, start + static_cast<uint32_t>(i)));
    block.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, value, 0, 0));
    i += n;
  }
  block.push_back(stmt(BPF_RET | BPF_K, kPass));
  // Every conditional jump: true goes on, false goes to the block after this one.
  for (std::size_t k = 0; k < block.size(); ++k)
    if (BPF_CLASS(block[k].code) == BPF_JMP) block[k].jf = static_cast<uint8_t>(block.size() - 1 - k);
  prog.insert(prog.end(), block.begin(), block.end());
}

// Sockets of this process bound to `port` (udpm's receive sockets are; its send sockets are not).
std::vector<int> sockets_on_port(int port) {
  std::vector<int> fds;
  DIR* dir = opendir("/proc/self/fd");
  if (!dir) return fds;
  while (const dirent* e = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0' || fd == dirfd(dir)) continue;
    sockaddr_in addr{};
    socklen_t len = sizeof(addr);
    int type = 0;
    socklen_t tlen = sizeof(type);
    if (getsockname(static_cast<int>(fd), reinterpret_cast<sockaddr*>(&addr), &len) != 0) continue;
    if (addr.sin_family != AF_INET || ntohs(addr.sin_port) != port) continue;
    if (getsockopt(static_cast<int>(fd), SOL_SOCKET, SO_TYPE, &type, &tlen) != 0 || type != SOCK_DGRAM)
      continue;
    fds.push_back(static_cast<int>(fd));
  }
  closedir(dir);
  std::sort(fds.begin(), fds.end());
  return fds;
}

void ignore(const lcm_recv_buf_t*, const char*, void*) {}

}  // namespace

bool kernel_matchable(const std::string& channel) {
  return channel == kEveryChannel || (channel.size() <= kMaxChannel && !match_bytes(channel).empty());
}

std::vector<sock_filter> lcm_channel_program(const std::vector<std::string>& channels, bool fragments) {
  std::vector<sock_filter> prog;
  prog.push_back(stmt(BPF_LD | BPF_W | BPF_ABS, kUdpPayloadOffset));  // too short to hold a magic: dropped
  prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, kFragmentMagic, 0, 1));
  prog.push_back(stmt(BPF_RET | BPF_K, fragments ? kPass : 0));
  prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, kShortMagic, 1, 0));
  prog.push_back(stmt(BPF_RET | BPF_K, 0));
  for (const auto& c : channels) {
    if (!kernel_matchable(c))
      throw std::invalid_argument("channel '" + c +
                                  "' cannot be matched in the kernel (a name of at most 63 letters, digits, "
                                  "'_', '-', '/', or such a prefix and \".*\")");
    if (c == kEveryChannel) {
      prog.push_back(stmt(BPF_RET | BPF_K, kPass));  // every short message: what follows is never reached
      return prog;
    }
    append_block(prog, match_bytes(c));
  }
  prog.push_back(stmt(BPF_RET | BPF_K, 0));
  return prog;
}

ReceiveFilter::ReceiveFilter(lcm::LCM& lcm, const std::string& url) {
  port_ = lcm_url::udpm_port(url.empty() ? lcm_url::default_url() : url);
  if (port_ < 0) {
    inactive_reason_ = "not a udpm bus";
    return;
  }
  const auto before = sockets_on_port(port_);
  lcm_t* c = lcm.getUnderlyingLCM();
  lcm_subscription_t* sub = lcm_subscribe(c, "JUGGLER_RECEIVE_SOCKET", &ignore, nullptr);  // makes the socket
  const auto after = sockets_on_port(port_);
  if (sub) lcm_unsubscribe(c, sub);
  std::vector<int> fresh;
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::back_inserter(fresh));
  if (fresh.size() != 1) {
    inactive_reason_ = fresh.empty() ? "the LCM instance had its receive socket already"
                                     : "two new sockets on the port at once";
    return;
  }
  fd_ = fresh.front();
  attach();
}

void ReceiveFilter::allow(const std::string& channel) {
  if (std::find(channels_.begin(), channels_.end(), channel) != channels_.end()) return;
  channels_.push_back(channel);
  if (!kernel_matchable(channel)) return turn_off("'" + channel + "' is a pattern the kernel cannot match");
  if (active()) attach();
}

void ReceiveFilter::attach() {
  auto prog = lcm_channel_program(channels_);
  sock_fprog fprog{static_cast<unsigned short>(prog.size()), prog.data()};
  if (setsockopt(fd_, SOL_SOCKET, SO_ATTACH_FILTER, &fprog, sizeof(fprog)) != 0)
    turn_off(std::string("the kernel refused the program: ") + std::strerror(errno));
}

void ReceiveFilter::turn_off(const std::string& why) {
  if (!inactive_reason_.empty()) return;
  inactive_reason_ = why;
  if (fd_ >= 0) {
    int unused = 0;
    setsockopt(fd_, SOL_SOCKET, SO_DETACH_FILTER, &unused, sizeof(unused));
  }
}

std::string ReceiveFilter::describe() const {
  if (!active()) return "no kernel filter (" + inactive_reason_ + ")";
  std::string s = "kernel filter on port " + std::to_string(port_) + ":";
  for (std::size_t i = 0; i < channels_.size(); ++i) s += (i ? ", " : " ") + channels_[i];
  return channels_.empty() ? s + " nothing yet" : s;
}

}  // namespace juggler::bus
