// Messages read straight from a udpm port: what LCM publishes arrives byte for byte with its arrival stamp,
// other channels and messages of several datagrams do not.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/time.h>

#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "daemon/bus/datagram_receiver.hpp"
#include "daemon/bus/receive_filter.hpp"
#include "daemon/common/lcm_url.hpp"

namespace juggler::bus {
namespace {

int64_t wall_us() {
  timeval tv{};
  gettimeofday(&tv, nullptr);
  return static_cast<int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
}

struct Got {
  std::string channel, bytes;
  int64_t utime;
};

// Everything readable within `ms`.
std::vector<Got> drain(DatagramReceiver& rx, int ms) {
  std::vector<Got> got;
  pollfd p{rx.fd(), POLLIN, 0};
  while (poll(&p, 1, ms) > 0) {
    lcm_recv_buf_t rb{};
    const char* ch = nullptr;
    while (rx.read(rb, ch))
      got.push_back({ch, std::string(static_cast<const char*>(rb.data), rb.data_size), rb.recv_utime});
  }
  return got;
}

TEST(DatagramReceiver, ReadsItsChannelsAsLcmPublishesThem) {
  const std::string url = lcm_url::on_port(24312) + "&recv_buf_size=1048576";
  ASSERT_TRUE(DatagramReceiver::supports(url));
  DatagramReceiver rx(url, {"IIWA_STATUS", "B"});
  EXPECT_EQ(rx.describe(), "reads IIWA_STATUS, B itself on port 24312 (kernel filter)");
  lcm::LCM pub(url);
  ASSERT_TRUE(pub.good());
  const int64_t t0 = wall_us();
  const std::string status(412, 's'), big(70000, 'x');
  pub.publish("IIWA_STATUS", status.data(), static_cast<unsigned>(status.size()));
  pub.publish("IIWA_STATUS_X", "no", 2);                            // another channel
  pub.publish("B", big.data(), static_cast<unsigned>(big.size()));  // two datagrams: not here
  pub.publish("B", "", 0);                                          // an empty payload
  pub.publish("IIWA_STATUS", "second", 6);
  const auto got = drain(rx, 200);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].channel, "IIWA_STATUS");
  EXPECT_EQ(got[0].bytes, status);
  EXPECT_EQ(got[1].channel, "B");
  EXPECT_EQ(got[1].bytes, "");
  EXPECT_EQ(got[2].bytes, "second");
  for (const auto& g : got) {  // the kernel's arrival stamp, on the wall clock as LCM's recv_utime
    EXPECT_GE(g.utime, t0);
    EXPECT_LT(g.utime, t0 + 1000000);
  }
  EXPECT_EQ(rx.bad(), 0);
  lcm_recv_buf_t rb{};
  const char* ch = nullptr;
  EXPECT_FALSE(rx.read(rb, ch));  // nothing queued: never blocks
}

TEST(DatagramReceiver, TwoReceiversAndLcmOnOnePortEachGetEveryMessage) {
  const std::string url = lcm_url::on_port(24313);
  DatagramReceiver a(url, {"A"}), b(url, {"A"});
  lcm::LCM lcm(url);
  int heard = 0;
  struct H {
    int* n;
    void on(const lcm::ReceiveBuffer*, const std::string&) { ++*n; }
  } h{&heard};
  lcm.subscribe("A", &H::on, &h)->setQueueCapacity(100);  // LCM keeps 30 by default
  for (int i = 0; i < 50; ++i) lcm.publish("A", &i, sizeof i);
  while (lcm.handleTimeout(100) > 0) {
  }
  EXPECT_EQ(drain(a, 100).size(), 50u);
  EXPECT_EQ(drain(b, 100).size(), 50u);
  EXPECT_EQ(heard, 50);
}

TEST(DatagramReceiver, EveryChannelGivesEachMessagesOwnChannel) {
  const std::string url = lcm_url::on_port(24314);
  DatagramReceiver rx(url, {kEveryChannel});
  lcm::LCM pub(url);
  pub.publish("FIRST", "1", 1);
  pub.publish(std::string(63, 'L'), "2", 1);  // LCM's longest name
  const std::string big(70000, 'x');
  pub.publish("BIG", big.data(), static_cast<unsigned>(big.size()));  // fragments: not read here
  const auto got = drain(rx, 200);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].channel, "FIRST");
  EXPECT_EQ(got[1].channel, std::string(63, 'L'));
  EXPECT_EQ(got[1].bytes, "2");
}

TEST(DatagramReceiver, OnlyUdpm) {
  EXPECT_FALSE(DatagramReceiver::supports("memq://"));
  EXPECT_FALSE(DatagramReceiver::supports("udpm://not-a-group:7667"));
  EXPECT_TRUE(DatagramReceiver::supports("udpm://239.255.76.67:7667?ttl=0"));
  try {
    DatagramReceiver rx("memq://", {"A"});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("memq://"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace juggler::bus
