// The last N control cycles, kept in a ring in the loop and written to a CSV file on a fault.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "daemon/controller/controller_types.hpp"

namespace juggler::controller {

//! One control cycle as recorded for diagnosis.
struct CycleRecord {
  std::int64_t utime = 0;                     //!< [us] robot clock
  std::int8_t mode = 0;                       //!< Mode
  JointVector q = JointVector::Zero();        //!< [rad] measured
  JointVector qd = JointVector::Zero();       //!< [rad/s] measured
  JointVector q_des = JointVector::Zero();    //!< [rad] desired
  JointVector qd_des = JointVector::Zero();   //!< [rad/s]
  JointVector qdd_des = JointVector::Zero();  //!< [rad/s^2]
  JointVector tau = JointVector::Zero();      //!< [Nm] overlay sent
};

//! Ring of the last `capacity` cycles; record() and freeze() are real-time safe, write_pending() is not.
class FaultRecorder {
 public:
  explicit FaultRecorder(int capacity);  //!< allocates both buffers
  //! Real-time: appends one cycle (overwrites the oldest).
  void record(const CycleRecord& r);
  //! Real-time: copies the ring for writing; false if the previous dump is not written yet.
  bool freeze(const char* reason);
  //! Not real-time: writes a pending dump to <dir>/juggler-controller-fault-<utime>.csv; returns the path or
  //! "".
  std::string write_pending(const std::string& dir);
  bool pending() const { return pending_.load(std::memory_order_acquire); }
  int capacity() const { return static_cast<int>(ring_.size()); }

 private:
  std::vector<CycleRecord> ring_, frozen_;
  int next_ = 0, count_ = 0, frozen_count_ = 0;
  char reason_[kReasonLength] = {0};
  std::atomic<bool> pending_{false};
};

}  // namespace juggler::controller
