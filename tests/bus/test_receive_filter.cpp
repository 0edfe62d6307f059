// The kernel channel filter: its program run by the real kernel on a UDP socket, and on real LCM udpm
// instances (two in one process on one port, as the controller has).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "daemon/bus/receive_filter.hpp"
#include "daemon/common/lcm_url.hpp"

namespace juggler::bus {
namespace {

std::string short_packet(const std::string& channel, const std::string& payload, bool nul = true) {
  std::string p = std::string("LC02") + std::string("\0\0\0\1", 4) + channel;
  if (nul) p += '\0';
  return p + payload;
}

// A receiving socket on loopback with the program attached, and a sender.
struct UdpPair {
  explicit UdpPair(const std::vector<std::string>& channels) {
    rx = socket(AF_INET, SOCK_DGRAM, 0);
    tx = socket(AF_INET, SOCK_DGRAM, 0);
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    if (bind(rx, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) throw std::runtime_error("bind");
    socklen_t len = sizeof(addr);
    getsockname(rx, reinterpret_cast<sockaddr*>(&addr), &len);
    auto prog = lcm_channel_program(channels);
    sock_fprog fprog{static_cast<unsigned short>(prog.size()), prog.data()};
    if (setsockopt(rx, SOL_SOCKET, SO_ATTACH_FILTER, &fprog, sizeof(fprog)) != 0)
      throw std::runtime_error(std::string("SO_ATTACH_FILTER: ") + std::strerror(errno));
    timeval tv{0, 200000};
    setsockopt(rx, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  }
  ~UdpPair() {
    close(rx);
    close(tx);
  }
  void send(const std::string& bytes) const {
    sendto(tx, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr));
  }
  // Everything that got through, up to and including the marker "END".
  std::vector<std::string> received() const {
    std::vector<std::string> got;
    char buf[2048];
    while (true) {
      const ssize_t n = recv(rx, buf, sizeof(buf), 0);
      if (n < 0) break;
      got.emplace_back(buf, static_cast<std::size_t>(n));
      if (got.back() == short_packet("END", "")) break;
    }
    return got;
  }
  int rx = -1, tx = -1;
  sockaddr_in addr{};
};

TEST(ReceiveFilter, ProgramPassesOnlyItsChannelsAndEveryFragment) {
  UdpPair pair({"IIWA_STATUS", "CAMERA_.*", "END", "ABC", "AB", "A"});
  const std::vector<std::string> pass = {
      short_packet("IIWA_STATUS", "payload"),
      short_packet("CAMERA_0", std::string(900, 'x')),
      short_packet("CAMERA_", ""),
      short_packet("ABC", "1"),  // names of 3, 2 and 1 bytes: the word, half-word and byte compares
      short_packet("AB", "2"),
      short_packet("A", ""),
      std::string("LC03") + std::string(16, '\0') + "ANY_CHANNEL",  // fragments pass whatever they carry
  };
  const std::vector<std::string> drop = {
      short_packet("IIWA_STATUS_EXTRA", "payload"),  // a longer name with the same start
      short_packet("IIWA_STATU", "S"),               // a shorter one
      short_packet("IIWA_COMMAND", "payload"),
      short_packet("IIWA_STATUS", "", false),  // no terminating NUL: the packet ends in the name
      short_packet("CAMERA", "_0"),
      short_packet("AC", ""),
      short_packet("", "A"),
      std::string("LC0"),                                                 // shorter than a magic
      std::string("XXXX") + std::string(4, '\0') + "IIWA_STATUS" + '\0',  // not LCM
  };
  for (std::size_t i = 0; i < std::max(pass.size(), drop.size()); ++i) {
    if (i < drop.size()) pair.send(drop[i]);
    if (i < pass.size()) pair.send(pass[i]);
  }
  pair.send(short_packet("END", ""));
  auto expected = pass;
  expected.push_back(short_packet("END", ""));
  EXPECT_EQ(pair.received(), expected);
}

TEST(ReceiveFilter, AProgramOfNoChannelPassesOnlyFragments) {
  UdpPair pair({});
  pair.send(short_packet("IIWA_STATUS", "x"));
  pair.send(std::string("LC03") + std::string(16, '\0'));
  const auto got = pair.received();  // ends on the timeout: END is not let through either
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].substr(0, 4), "LC03");
}

TEST(ReceiveFilter, EveryChannelPassesEveryShortMessageAndNoFragmentIfAsked) {
  UdpPair pair({".*"});
  pair.send(short_packet("ANY", "x"));
  pair.send("XXXX1234ANY");  // not LCM
  pair.send(short_packet("END", ""));
  EXPECT_EQ(pair.received(), (std::vector<std::string>{short_packet("ANY", "x"), short_packet("END", "")}));
}

TEST(ReceiveFilter, ChannelsTheKernelCannotMatchAreNamed) {
  EXPECT_TRUE(kernel_matchable("IIWA_STATUS"));
  EXPECT_TRUE(kernel_matchable("CAMERA_.*"));
  EXPECT_TRUE(kernel_matchable("robot/arm-1"));
  EXPECT_TRUE(kernel_matchable(".*"));  // every channel
  EXPECT_FALSE(kernel_matchable("*"));
  EXPECT_FALSE(kernel_matchable("A|B"));
  EXPECT_FALSE(kernel_matchable("CAMERA_[0-2]"));
  EXPECT_FALSE(kernel_matchable(std::string(64, 'A')));
  EXPECT_TRUE(kernel_matchable(std::string(63, 'A')));
  try {
    lcm_channel_program({"IIWA_STATUS", "A|B"});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'A|B'"), std::string::npos) << e.what();
  }
}

struct Count {
  int a = 0, b = 0;
  void on_a(const lcm::ReceiveBuffer*, const std::string&) { ++a; }
  void on_b(const lcm::ReceiveBuffer*, const std::string&) { ++b; }
};

void handle_for(lcm::LCM& lcm, std::chrono::milliseconds d) {
  const auto end = std::chrono::steady_clock::now() + d;
  while (std::chrono::steady_clock::now() < end) lcm.handleTimeout(5);
}

TEST(ReceiveFilter, TwoLcmInstancesOnOnePortEachHearOnlyWhatTheirFilterAllows) {
  const std::string url = lcm_url::on_port(24310);
  lcm::LCM first(url), second(url), publisher(url);
  ASSERT_TRUE(first.good() && second.good() && publisher.good());
  ReceiveFilter first_filter(first, url), second_filter(second, url);
  ASSERT_TRUE(first_filter.active()) << first_filter.describe();
  ASSERT_TRUE(second_filter.active()) << second_filter.describe();
  Count c1, c2;
  // Each instance subscribes to both channels, but its kernel filter lets one through: what it does not
  // allow never reaches LCM.
  first_filter.allow("A");
  second_filter.allow("B");
  first.subscribe("A", &Count::on_a, &c1);
  first.subscribe("B", &Count::on_b, &c1);
  second.subscribe("A", &Count::on_a, &c2);
  second.subscribe("B", &Count::on_b, &c2);
  EXPECT_EQ(first_filter.describe(), "kernel filter on port 24310: A");
  const char byte = 1;
  for (int i = 0; i < 20; ++i) {
    publisher.publish("A", &byte, 1);
    publisher.publish("B", &byte, 1);
    publisher.publish("C", &byte, 1);
  }
  std::thread t([&] { handle_for(second, std::chrono::milliseconds(300)); });
  handle_for(first, std::chrono::milliseconds(300));
  t.join();
  EXPECT_EQ(c1.a, 20);
  EXPECT_EQ(c1.b, 0);
  EXPECT_EQ(c2.a, 0);
  EXPECT_EQ(c2.b, 20);
  // A pattern the kernel cannot match turns the filter off: everything reaches LCM again.
  first_filter.allow("B|C");
  EXPECT_FALSE(first_filter.active());
  EXPECT_NE(first_filter.describe().find("'B|C' is a pattern the kernel cannot match"), std::string::npos);
  for (int i = 0; i < 5; ++i) publisher.publish("B", &byte, 1);
  handle_for(first, std::chrono::milliseconds(200));
  EXPECT_EQ(c1.b, 5);
}

TEST(ReceiveFilter, InactiveWhereItCannotTellTheSocket) {
  lcm::LCM memq("memq://");
  ReceiveFilter on_memq(memq, "memq://");
  EXPECT_FALSE(on_memq.active());
  EXPECT_EQ(on_memq.describe(), "no kernel filter (not a udpm bus)");

  const std::string url = lcm_url::on_port(24311);
  lcm::LCM late(url);
  Count c;
  late.subscribe("A", &Count::on_a, &c);  // the receive socket exists before the filter
  ReceiveFilter after(late, url);
  EXPECT_FALSE(after.active());
  EXPECT_NE(after.describe().find("had its receive socket already"), std::string::npos);
}

}  // namespace
}  // namespace juggler::bus
