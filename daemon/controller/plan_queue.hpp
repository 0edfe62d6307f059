// The real-time plan queue: segments by start time, each owned by the PreparedPlan it came from. A new plan
// replaces everything from its first segment's start on. Fixed capacity; no allocation, no locks.
#pragma once

#include <array>
#include <cstdint>

#include "daemon/controller/plan.hpp"

namespace juggler::controller {

constexpr int kMaxQueuedSegments = 64;  //!< segments in the queue
constexpr int kMaxLivePlans = 8;        //!< plans with segments still queued

//! Segments in time order over a set of owning plans; plans no longer referenced are handed back.
class PlanQueue {
 public:
  //! One queued segment, possibly cut short by a later plan.
  struct Entry {
    const PreparedSegment* segment = nullptr;
    std::int64_t begin_utime = 0;  //!< [us]
    std::int64_t end_utime = 0;    //!< [us] (cut at the next plan's start)
    int plan_slot = -1;
  };

  bool empty() const { return size_ == 0; }
  int size() const { return size_; }
  const Entry& at(int i) const { return entries_[i]; }
  std::int64_t begin_utime() const { return size_ ? entries_[0].begin_utime : 0; }
  std::int64_t end_utime() const { return size_ ? entries_[size_ - 1].end_utime : 0; }

  //! The entry active at `utime` (begin <= utime < end), or nullptr.
  const Entry* find(std::int64_t utime) const;
  //! True when a plan with `n` segments starting at `from_utime` fits (slots and entries).
  bool can_splice(int n, std::int64_t from_utime) const;
  //! Replaces everything from plan->segments[0].begin_utime on by the plan's segments (ownership taken).
  void splice(PreparedPlan* plan);
  //! Drops segments that ended at or before `utime`.
  void drop_before(std::int64_t utime);
  //! Drops everything.
  void clear();
  //! A plan no longer referenced by any entry (ownership returned to the caller); false when none.
  bool take_retired(PreparedPlan*& out);

 private:
  void retire_unreferenced();
  std::array<Entry, kMaxQueuedSegments> entries_{};
  int size_ = 0;
  std::array<PreparedPlan*, kMaxLivePlans> plans_{};
  std::array<PreparedPlan*, kMaxLivePlans + 1> retired_{};
  int retired_count_ = 0;
};

}  // namespace juggler::controller
