#include "daemon/controller/plan_queue.hpp"

namespace juggler::controller {

const PlanQueue::Entry* PlanQueue::find(std::int64_t utime) const {
  for (int i = 0; i < size_; ++i)
    if (entries_[i].begin_utime <= utime && utime < entries_[i].end_utime) return &entries_[i];
  return nullptr;
}

bool PlanQueue::can_splice(int n, std::int64_t from_utime) const {
  int kept = 0;
  for (int i = 0; i < size_; ++i)
    if (entries_[i].begin_utime < from_utime) ++kept;
  int free_slots = 0;
  for (auto* p : plans_)
    if (!p) ++free_slots;
  // A slot frees only when all its entries go; be conservative and require one free slot now.
  return kept + n <= kMaxQueuedSegments && free_slots > 0 && retired_count_ < kMaxLivePlans;
}

void PlanQueue::splice(PreparedPlan* plan) {
  const std::int64_t from = plan->segments.front().begin_utime;
  int kept = 0;
  for (int i = 0; i < size_; ++i) {
    if (entries_[i].begin_utime >= from) continue;
    entries_[kept] = entries_[i];
    if (entries_[kept].end_utime > from) entries_[kept].end_utime = from;
    ++kept;
  }
  size_ = kept;
  int slot = 0;
  while (slot < kMaxLivePlans && plans_[slot]) ++slot;
  plans_[slot] = plan;
  const int n = static_cast<int>(plan->segments.size());
  for (int k = 0; k < n && size_ < kMaxQueuedSegments; ++k) {
    const auto& s = plan->segments[k];
    Entry& e = entries_[size_++];
    e.segment = &s;
    e.begin_utime = s.begin_utime;
    e.end_utime = k + 1 < n ? plan->segments[k + 1].begin_utime : s.end_utime;
    e.plan_slot = slot;
  }
  retire_unreferenced();
}

void PlanQueue::drop_before(std::int64_t utime) {
  int kept = 0;
  for (int i = 0; i < size_; ++i)
    if (entries_[i].end_utime > utime) entries_[kept++] = entries_[i];
  if (kept != size_) {
    size_ = kept;
    retire_unreferenced();
  }
}

void PlanQueue::clear() {
  size_ = 0;
  retire_unreferenced();
}

void PlanQueue::retire_unreferenced() {
  for (int s = 0; s < kMaxLivePlans; ++s) {
    if (!plans_[s]) continue;
    bool used = false;
    for (int i = 0; i < size_ && !used; ++i) used = entries_[i].plan_slot == s;
    if (!used && retired_count_ < static_cast<int>(retired_.size())) {
      retired_[retired_count_++] = plans_[s];
      plans_[s] = nullptr;
    }
  }
}

bool PlanQueue::take_retired(PreparedPlan*& out) {
  if (!retired_count_) return false;
  out = retired_[--retired_count_];
  return true;
}

}  // namespace juggler::controller
