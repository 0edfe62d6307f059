// Real-time set-up of the calling thread: SCHED_FIFO, mlockall, CPU affinity, and for the process a zero CPU
// wake-up latency request, each when permitted.
#pragma once

#include <string>

namespace juggler {

//! What to ask for.
struct RealtimeRequest {
  int priority = 80;        //!< SCHED_FIFO priority (1..99)
  int cpu = -1;             //!< CPU to pin to, -1: none
  bool lock_memory = true;  //!< mlockall(MCL_CURRENT | MCL_FUTURE)
  //! Hold a 0 us CPU latency QoS request (/dev/cpu_dma_latency) for the rest of the process: idle CPUs poll
  //! instead of entering an idle state they take time to leave (cyclictest does the same). Said in the
  //! line, not enforced: a cell may have the deep idle states off already (firmware, kernel command line).
  bool cpu_latency_zero = true;
  bool enforce = false;  //!< true: throw std::runtime_error if anything asked for was not obtained
};

//! What was obtained, and one line saying so.
struct RealtimeResult {
  bool fifo = false, locked = false, pinned = false, cpu_latency_zero = false;
  std::string line;  //!< e.g. "real time: SCHED_FIFO 80 yes, mlockall yes, CPU 1 yes, CPU latency 0 us yes"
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
