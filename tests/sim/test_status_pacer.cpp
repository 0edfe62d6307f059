// The simulated robot's status clock: frames leave in order, never before their deadline; late frames leave
// at once and are counted; a stall moves the schedule; pending frames are sent or dropped at stop.
#include <gtest/gtest.h>

#include <mutex>
#include <thread>
#include <vector>

#include "sim/node/status_pacer.hpp"

namespace juggler::sim {
namespace {

using Clock = StatusPacer::Clock;
using std::chrono::milliseconds;

struct Recorder {
  std::mutex mu;
  std::vector<std::pair<std::string, Clock::time_point>> sent;
  StatusPacer::Sink sink() {
    return [this](const StatusPacer::Message& m) {
      std::lock_guard<std::mutex> lk(mu);
      sent.emplace_back(m.channel, Clock::now());
    };
  }
};

RealtimeRequest no_realtime() {
  RealtimeRequest r;
  r.priority = 1;
  r.lock_memory = false;  // a unit test does not lock the test runner's memory
  r.cpu_latency_zero = false;
  return r;
}

StatusPacer::Frame frame(const std::string& channel) { return {StatusPacer::Message{channel, {1, 2, 3}}}; }

TEST(StatusPacer, FramesLeaveInOrderAndNeverBeforeTheirDeadline) {
  Recorder rec;
  const auto period = milliseconds(2);
  StatusPacer pacer(rec.sink(), period, no_realtime());
  const Clock::time_point first = Clock::now() + milliseconds(100);
  pacer.start(first);
  for (int k = 0; k < 10; ++k) pacer.submit(frame("F" + std::to_string(k)));  // all handed over early
  pacer.stop(true);
  ASSERT_EQ(rec.sent.size(), 10u);
  EXPECT_EQ(pacer.sent(), 10);
  EXPECT_EQ(pacer.late(), 0);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(rec.sent[k].first, "F" + std::to_string(k));
    EXPECT_GE(rec.sent[k].second, first + period * k) << "frame " << k << " left before its deadline";
  }
  // every frame was there at its deadline: each wake-up timed, none before its deadline
  const StatusPacer::Timing t = pacer.timing();
  EXPECT_EQ(t.frames, 10);
  EXPECT_GE(t.wake_p50, 0.0);
  EXPECT_LE(t.wake_p50, t.wake_p99);
  EXPECT_LE(t.wake_p99, t.wake_max);
  EXPECT_LE(t.send_p50, t.send_max);
}

TEST(StatusPacer, AFrameHandedOverAfterItsDeadlineLeavesAtOnceAndIsCountedLate) {
  Recorder rec;
  StatusPacer pacer(rec.sink(), milliseconds(1), no_realtime());
  pacer.start(Clock::now());
  std::this_thread::sleep_for(milliseconds(5));
  const Clock::time_point handed = Clock::now();
  pacer.submit(frame("late"));
  pacer.stop(true);
  EXPECT_EQ(pacer.late(), 1);
  ASSERT_EQ(rec.sent.size(), 1u);
  EXPECT_GE(rec.sent[0].second, handed);
  EXPECT_GE(pacer.last_sent_at(), handed);
  EXPECT_EQ(pacer.timing().frames, 0) << "a late frame's send is not a wake-up to time";
}

TEST(StatusPacer, AStallLongerThanTheResyncLimitStartsTheScheduleAgainFromNow) {
  Recorder rec;
  const auto period = milliseconds(20);
  StatusPacer pacer(rec.sink(), period, no_realtime());
  const Clock::time_point first = Clock::now();
  pacer.start(first);
  std::this_thread::sleep_for(StatusPacer::kResyncAfter + milliseconds(20));
  const Clock::time_point handed = Clock::now();
  pacer.submit(frame("after the stall"));
  // Without the resync the next deadline would be first + 20 ms, long past: every later frame would be late.
  EXPECT_GE(pacer.deadline_ahead(0), handed + period);
  pacer.submit(frame("next"));
  pacer.stop(true);
  EXPECT_EQ(pacer.late(), 1);
  ASSERT_EQ(rec.sent.size(), 2u);
  EXPECT_GE(rec.sent[1].second, handed + period);
}

TEST(StatusPacer, RebaseSetsTheDeadlineOfTheNextFrame) {
  Recorder rec;
  StatusPacer pacer(rec.sink(), milliseconds(1), no_realtime());
  pacer.start(Clock::now());
  const Clock::time_point resume = Clock::now() + milliseconds(30);
  pacer.rebase(resume);  // as after a pause
  EXPECT_EQ(pacer.deadline_ahead(0), resume);
  EXPECT_EQ(pacer.deadline_ahead(2), resume + milliseconds(2));
  pacer.submit(frame("resumed"));
  pacer.stop(true);
  ASSERT_EQ(rec.sent.size(), 1u);
  EXPECT_GE(rec.sent[0].second, resume);
  EXPECT_EQ(pacer.late(), 0);
}

TEST(StatusPacer, StopWithoutSendingDropsWhatIsPendingAndAnEmptyFrameTakesItsSlot) {
  Recorder rec;
  const auto period = milliseconds(1);
  StatusPacer pacer(rec.sink(), period, no_realtime());
  const Clock::time_point first = Clock::now() + milliseconds(200);
  pacer.start(first);
  pacer.submit({});  // a period whose status is not sent: nothing leaves, the next frame keeps its deadline
  EXPECT_EQ(pacer.deadline_ahead(0), first + period);
  pacer.submit(frame("due in 201 ms"));
  pacer.submit(frame("never"));
  pacer.stop(false);
  EXPECT_TRUE(rec.sent.empty()) << "stopped before the first deadline: nothing is sent";
}

TEST(StatusPacer, AZeroPeriodIsRefused) {
  EXPECT_THROW(StatusPacer([](const StatusPacer::Message&) {}, std::chrono::nanoseconds(0), no_realtime()),
               std::invalid_argument);
}

}  // namespace
}  // namespace juggler::sim
