#include "sim/node/status_pacer.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <future>
#include <stdexcept>

#include "daemon/common/stats.hpp"

namespace juggler::sim {
namespace {

// Sleeps until `t` on CLOCK_MONOTONIC (steady_clock's clock on Linux), to an absolute deadline so that
// wake-up errors do not add up from one period to the next.
void sleep_until(StatusPacer::Clock::time_point t) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  const timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

StatusPacer::StatusPacer(Sink sink, std::chrono::nanoseconds period, RealtimeRequest rt)
    : sink_(std::move(sink)), period_(period), rt_(rt) {
  if (period_.count() <= 0) throw std::invalid_argument("StatusPacer: the period must be positive");
}

StatusPacer::~StatusPacer() { stop(); }

std::string StatusPacer::start(Clock::time_point first) {
  if (thread_.joinable()) throw std::logic_error("StatusPacer: started twice");
  {
    std::lock_guard<std::mutex> lk(mu_);
    base_ = first;
    base_index_ = submitted_;
  }
  std::promise<RealtimeResult> obtained;
  auto result = obtained.get_future();
  thread_ = std::thread([this, &obtained] {
    RealtimeRequest r = rt_;
    r.enforce = false;  // decided below, on the starting thread, so that the error reaches the caller
    obtained.set_value(apply_realtime(r));
    loop();
  });
  const RealtimeResult got = result.get();
  const bool ok = got.fifo && (got.locked || !rt_.lock_memory) && (got.pinned || rt_.cpu < 0);
  if (rt_.enforce && !ok) {
    stop();
    throw std::runtime_error("status clock " + got.line + ": not all real-time settings obtained");
  }
  return got.line;
}

void StatusPacer::submit(Frame frame) {
  const auto now = Clock::now();
  {
    std::lock_guard<std::mutex> lk(mu_);
    Clock::time_point due = due_of(submitted_);
    if (now > due) {
      late_.fetch_add(1);
      if (now - due > kResyncAfter) {  // far behind (a stall): start the schedule again from now
        base_ = now;
        base_index_ = submitted_;
        due = now;
      }
    }
    queue_.push_back(Pending{std::move(frame), due});
    ++submitted_;
  }
  cv_.notify_one();
}

void StatusPacer::rebase(Clock::time_point t) {
  std::lock_guard<std::mutex> lk(mu_);
  base_ = t;
  base_index_ = submitted_;
}

StatusPacer::Clock::time_point StatusPacer::deadline_ahead(int64_t ahead) const {
  std::lock_guard<std::mutex> lk(mu_);
  return due_of(submitted_ + ahead);
}

void StatusPacer::stop(bool send_pending) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    stopping_ = true;
    send_pending_ = send_pending;
  }
  cv_.notify_one();
  if (thread_.joinable()) thread_.join();
}

StatusPacer::Timing StatusPacer::timing() const {
  Timing t;
  t.frames = std::min<int64_t>(timed_, static_cast<int64_t>(kTimingFrames));
  if (t.frames == 0) return t;
  auto figures = [&](std::vector<float> v, double& p50, double& p99, double& max) {
    v.resize(static_cast<std::size_t>(t.frames));
    p50 = stats::percentile(v, 0.5);
    p99 = stats::percentile(v, 0.99);
    max = *std::max_element(v.begin(), v.end());
  };
  figures(wake_us_, t.wake_p50, t.wake_p99, t.wake_max);
  figures(send_us_, t.send_p50, t.send_p99, t.send_max);
  return t;
}

void StatusPacer::loop() {
  std::unique_lock<std::mutex> lk(mu_);
  for (;;) {
    if (stopping_ && (!send_pending_ || queue_.empty())) return;
    // Sleep to the next deadline first: the frame is normally handed over before it, so the physics thread's
    // hand-over wakes nobody; only a frame not there at its deadline is waited for.
    const Clock::time_point due = queue_.empty() ? due_of(sent_index_) : queue_.front().due;
    bool on_time = false;  // woken at the deadline with the frame there: a wake-up to time
    if (Clock::now() < due) {
      lk.unlock();
      sleep_until(due);
      lk.lock();
      on_time = !queue_.empty() && queue_.front().due == due;
    }
    cv_.wait(lk, [this] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) continue;  // stopping
    if (stopping_ && !send_pending_) return;
    if (Clock::now() < queue_.front().due) continue;  // handed over for later (after a rebase)
    Pending p = std::move(queue_.front());
    queue_.pop_front();
    ++sent_index_;
    lk.unlock();
    const Clock::time_point t0 = Clock::now();
    last_sent_ns_.store(t0.time_since_epoch().count());
    for (const auto& m : p.frame) sink_(m);
    sent_.fetch_add(1);
    if (on_time) {
      const auto i = static_cast<std::size_t>(timed_++ % static_cast<int64_t>(kTimingFrames));
      wake_us_[i] = std::chrono::duration<float, std::micro>(t0 - due).count();
      send_us_[i] = std::chrono::duration<float, std::micro>(Clock::now() - t0).count();
    }
    lk.lock();
  }
}

}  // namespace juggler::sim
