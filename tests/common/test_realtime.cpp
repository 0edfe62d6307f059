// Real-time set-up: the CPU latency request is held for the process and said in the line, whether or not it
// was granted; it is not asked for when not requested.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <thread>

#include "daemon/common/realtime.hpp"

namespace juggler {
namespace {

// Applied on a thread of its own, so that the test runner's thread keeps its scheduling.
RealtimeResult apply_on_a_thread(const RealtimeRequest& r) {
  RealtimeResult got;
  std::thread t([&] { got = apply_realtime(r); });
  t.join();
  return got;
}

RealtimeRequest request(bool cpu_latency_zero) {
  RealtimeRequest r;
  r.priority = 1;
  r.lock_memory = false;  // a unit test does not lock the test runner's memory
  r.cpu_latency_zero = cpu_latency_zero;
  return r;
}

TEST(Realtime, TheCpuLatencyRequestIsHeldWhileTheProcessRunsAndSaidInTheLine) {
  const RealtimeResult got = apply_on_a_thread(request(true));
  if (!got.cpu_latency_zero) {  // not permitted here (e.g. not root): said, with the reason
    EXPECT_NE(got.line.find("CPU latency 0 us NO ("), std::string::npos) << got.line;
    return;
  }
  EXPECT_NE(got.line.find("CPU latency 0 us yes"), std::string::npos) << got.line;
  // The kernel's current CPU latency target is the smallest request held: ours, after the thread that made
  // it has ended.
  const int fd = open("/dev/cpu_dma_latency", O_RDONLY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  int32_t target = -1;
  ASSERT_EQ(read(fd, &target, sizeof target), static_cast<ssize_t>(sizeof target));
  close(fd);
  EXPECT_EQ(target, 0);
  // Asked again: the same request, still held.
  EXPECT_TRUE(apply_on_a_thread(request(true)).cpu_latency_zero);
}

TEST(Realtime, TheCpuLatencyRequestIsNotMadeWhenNotAskedFor) {
  const RealtimeResult got = apply_on_a_thread(request(false));
  EXPECT_FALSE(got.cpu_latency_zero);
  EXPECT_EQ(got.line.find("CPU latency"), std::string::npos) << got.line;
}

}  // namespace
}  // namespace juggler
