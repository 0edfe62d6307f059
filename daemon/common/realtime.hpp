// Real-time set-up of the calling thread: SCHED_FIFO, mlockall, CPU affinity, each when permitted.
#pragma once

#include <string>

namespace juggler {

//! What to ask for.
struct RealtimeRequest {
  int priority = 80;        //!< SCHED_FIFO priority (1..99)
  int cpu = -1;             //!< CPU to pin to, -1: none
  bool lock_memory = true;  //!< mlockall(MCL_CURRENT | MCL_FUTURE)
  bool enforce = false;     //!< true: throw std::runtime_error if anything asked for was not obtained
};

//! What was obtained, and one line saying so.
struct RealtimeResult {
  bool fifo = false, locked = false, pinned = false;
  std::string line;  //!< e.g. "real time: SCHED_FIFO 80 yes, mlockall yes, CPU 1 yes"
};

//! Applies the request to the calling thread (and mlockall to the process); never silent about failures.
RealtimeResult apply_realtime(const RealtimeRequest& r);

//! While it lives, a SCHED_FIFO calling thread runs `by` priority levels lower (at least 1), so that the
//! threads it starts meanwhile (they inherit its policy) run below it; restored when it goes. Nothing for
//! a thread that is not SCHED_FIFO.
class ThreadPriorityBelow {
 public:
  explicit ThreadPriorityBelow(int by);
  ~ThreadPriorityBelow();
  ThreadPriorityBelow(const ThreadPriorityBelow&) = delete;
  ThreadPriorityBelow& operator=(const ThreadPriorityBelow&) = delete;

 private:
  int policy_ = 0, priority_ = 0;
};

}  // namespace juggler
