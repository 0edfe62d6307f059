#include "daemon/controller/fault_recorder.hpp"

#include <cstdio>
#include <cstring>

namespace juggler::controller {

FaultRecorder::FaultRecorder(int capacity) : ring_(capacity > 0 ? capacity : 1), frozen_(ring_.size()) {}

void FaultRecorder::record(const CycleRecord& r) {
  ring_[next_] = r;
  next_ = (next_ + 1) % static_cast<int>(ring_.size());
  if (count_ < static_cast<int>(ring_.size())) ++count_;
}

bool FaultRecorder::freeze(const char* reason) {
  if (pending_.load(std::memory_order_acquire)) return false;
  const int n = static_cast<int>(ring_.size());
  for (int i = 0; i < count_; ++i) frozen_[i] = ring_[(next_ - count_ + i + n) % n];
  frozen_count_ = count_;
  std::snprintf(reason_, sizeof reason_, "%s", reason);
  pending_.store(true, std::memory_order_release);
  return true;
}

std::string FaultRecorder::write_pending(const std::string& dir) {
  if (!pending_.load(std::memory_order_acquire)) return "";
  const long long utime = frozen_count_ ? static_cast<long long>(frozen_[frozen_count_ - 1].utime) : 0;
  std::string path = dir + "/juggler-controller-fault-" + std::to_string(utime) + ".csv";
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) {
    pending_.store(false, std::memory_order_release);
    return "";
  }
  std::fprintf(f, "# fault: %s\n# last %d cycles\nutime,mode", reason_, frozen_count_);
  for (const char* name : {"q", "qd", "q_des", "qd_des", "qdd_des", "tau"})
    for (int j = 0; j < kNumJoints; ++j) std::fprintf(f, ",%s%d", name, j + 1);
  std::fprintf(f, "\n");
  for (int i = 0; i < frozen_count_; ++i) {
    const auto& r = frozen_[i];
    std::fprintf(f, "%lld,%d", static_cast<long long>(r.utime), r.mode);
    for (const JointVector* v : {&r.q, &r.qd, &r.q_des, &r.qd_des, &r.qdd_des, &r.tau})
      for (int j = 0; j < kNumJoints; ++j) std::fprintf(f, ",%.9g", (*v)(j));
    std::fprintf(f, "\n");
  }
  std::fclose(f);
  pending_.store(false, std::memory_order_release);
  return path;
}

}  // namespace juggler::controller
