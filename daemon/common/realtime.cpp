#include "daemon/common/realtime.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace juggler {
namespace {

// The process's CPU latency QoS request: 0 on success, else the errno. The kernel keeps the request while
// the file stays open and drops it when the process ends, however it ends.
int hold_cpu_latency_zero() {
  static const int error = [] {
    const int fd = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
    if (fd < 0) return errno;
    const int32_t zero = 0;
    if (write(fd, &zero, sizeof zero) != static_cast<ssize_t>(sizeof zero)) {
      const int e = errno;
      close(fd);
      return e;
    }
    return 0;  // fd stays open for the process's lifetime
  }();
  return error;
}

}  // namespace

RealtimeResult apply_realtime(const RealtimeRequest& r) {
  RealtimeResult out;
  std::string line = "real time:";
  sched_param sp{};
  sp.sched_priority = r.priority;
  const int e1 = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  out.fifo = e1 == 0;
  line += " SCHED_FIFO " + std::to_string(r.priority) +
          (out.fifo ? " yes" : std::string(" NO (") + std::strerror(e1) + ")");
  if (r.lock_memory) {
    out.locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    line +=
        std::string(", mlockall ") + (out.locked ? "yes" : std::string("NO (") + std::strerror(errno) + ")");
  } else {
    line += ", mlockall not requested";
  }
  if (r.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(r.cpu, &set);
    const int e3 = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    out.pinned = e3 == 0;
    line += ", CPU " + std::to_string(r.cpu) +
            (out.pinned ? " yes" : std::string(" NO (") + std::strerror(e3) + ")");
  } else {
    line += ", CPU affinity not requested";
  }
  if (r.cpu_latency_zero) {
    const int e4 = hold_cpu_latency_zero();
    out.cpu_latency_zero = e4 == 0;
    line += std::string(", CPU latency 0 us ") +
            (out.cpu_latency_zero ? "yes" : std::string("NO (") + std::strerror(e4) + ")");
  }
  line += r.enforce ? " [--rt enforce]" : " [--rt ignore]";
  out.line = line;
  const bool ok = out.fifo && (out.locked || !r.lock_memory) && (out.pinned || r.cpu < 0);
  if (r.enforce && !ok) throw std::runtime_error(line + ": not all real-time settings obtained");
  return out;
}

ThreadPriorityBelow::ThreadPriorityBelow(int by) {
  sched_param sp{};
  if (pthread_getschedparam(pthread_self(), &policy_, &sp) != 0 || policy_ != SCHED_FIFO) return;
  priority_ = sp.sched_priority;
  sched_param lower{};
  lower.sched_priority = std::max(1, priority_ - by);
  pthread_setschedparam(pthread_self(), SCHED_FIFO, &lower);
}

ThreadPriorityBelow::~ThreadPriorityBelow() {
  if (policy_ != SCHED_FIFO) return;
  sched_param sp{};
  sp.sched_priority = priority_;
  pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
}

}  // namespace juggler
