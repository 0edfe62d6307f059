// The simulated robot's clock in real time: a thread of its own, at a real-time priority, sends the status of
// period k at its absolute deadline (first + k * period), whatever the physics, the cameras or LCM intake
// are doing on the other threads. The physics thread hands each period's encoded messages over ahead of
// time; a frame handed over after its deadline leaves at once and is counted late (docs/sim.md "The robot
// clock").
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "daemon/common/realtime.hpp"

namespace juggler::sim {

class StatusPacer {
 public:
  using Clock = std::chrono::steady_clock;
  //! One encoded LCM message.
  struct Message {
    std::string channel;
    std::vector<uint8_t> bytes;
  };
  //! What leaves at one deadline (may be empty: a period whose status is not sent still takes its slot).
  using Frame = std::vector<Message>;
  //! Sends one message (on the pacer's thread).
  using Sink = std::function<void(const Message&)>;

  //! A frame handed over this far after its deadline moves the schedule: its deadline becomes now.
  static constexpr std::chrono::milliseconds kResyncAfter{100};

  StatusPacer(Sink sink, std::chrono::nanoseconds period, RealtimeRequest rt);
  ~StatusPacer();
  StatusPacer(const StatusPacer&) = delete;
  StatusPacer& operator=(const StatusPacer&) = delete;

  //! Starts the thread, frame 0 due at `first`. Returns the line saying what real time the thread obtained;
  //! throws std::runtime_error if the request enforces it and it was not obtained.
  std::string start(Clock::time_point first);
  //! Hands over the frame for the next deadline (frames leave in order, one per deadline).
  void submit(Frame frame);
  //! The next frame handed over is due at `t` (after a pause), the later ones a period apart.
  void rebase(Clock::time_point t);
  //! The deadline of the frame `ahead` frames after the last one handed over (0: the next to hand over, -1:
  //! the last handed over).
  Clock::time_point deadline_ahead(int64_t ahead) const;
  //! Stops and joins the thread. Frames not yet sent are sent at their deadlines first if `send_pending`,
  //! else dropped. Idempotent.
  void stop(bool send_pending = false);

  int64_t sent() const { return sent_.load(); }  //!< frames sent
  int64_t late() const { return late_.load(); }  //!< frames handed over after their deadline
  //! When the last frame left (just before its first message was sent).
  Clock::time_point last_sent_at() const { return Clock::time_point(Clock::duration(last_sent_ns_.load())); }

  //! How the thread kept its deadlines over the last kTimingFrames frames sent on time [us]: wake-up (the
  //! deadline to the thread running again) and send (the frame's messages handed to the socket).
  struct Timing {
    double wake_p50 = 0, wake_p99 = 0, wake_max = 0, send_p50 = 0, send_p99 = 0, send_max = 0;
    int64_t frames = 0;
  };
  static constexpr std::size_t kTimingFrames = 1 << 16;
  //! Valid once stopped.
  Timing timing() const;

 private:
  struct Pending {
    Frame frame;
    Clock::time_point due;
  };
  void loop();
  Clock::time_point due_of(int64_t k) const { return base_ + period_ * (k - base_index_); }

  Sink sink_;
  const std::chrono::nanoseconds period_;
  const RealtimeRequest rt_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Pending> queue_;
  Clock::time_point base_;  // the deadline of frame base_index_
  int64_t base_index_ = 0;
  int64_t submitted_ = 0;   // frames handed over
  int64_t sent_index_ = 0;  // frames taken off the queue by the pacer's thread
  bool stopping_ = false, send_pending_ = false;
  std::thread thread_;
  std::atomic<int64_t> sent_{0}, late_{0};
  std::atomic<Clock::rep> last_sent_ns_{0};
  // the pacer's thread only, read after it is joined; preallocated (nothing allocates on the thread)
  std::vector<float> wake_us_ = std::vector<float>(kTimingFrames),
                     send_us_ = std::vector<float>(kTimingFrames);
  int64_t timed_ = 0;
};

}  // namespace juggler::sim
