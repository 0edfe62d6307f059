// The run summary's scorers, one per concern. Each takes the decoded messages of its channels in log order
// and writes its part of the Summary and of the bus's Counters; summarize_log (summary.cpp) decodes and hands
// out.
#pragma once

#include <cstdint>
#include <juggler/ball_state_t.hpp>
#include <juggler/ball_truth_t.hpp>
#include <juggler/controller_status_t.hpp>
#include <juggler/fri_state_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/perception_status_t.hpp>
#include <juggler/planner_status_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <juggler/sim_status_t.hpp>
#include <vector>

#include "daemon/common/robot_description.hpp"
#include "tools/run/perception_score.hpp"
#include "tools/run/summary.hpp"

namespace juggler::run {

//! The counters of one status channel over the whole run. A restarted process counts from 0 again: when any
//! of its counters goes down, what the process before it had counted is kept and the new counts add to it.
class RunTotals {
 public:
  std::vector<long> add(const std::vector<long>& now);
  int restarts() const { return restarts_; }

 private:
  std::vector<long> last_, base_;
  int restarts_ = 0;
};

//! How still the arm stays over a window of statuses: the largest |velocity estimate| and the largest
//! distance from the window's first pose (both -1 until the window's first status).
class StillnessWindow {
 public:
  void add(const juggler::iiwa_status_t& m, double* speed_max, double* drift_max);

 private:
  bool started_ = false;
  JointVector q0_ = JointVector::Zero();
};

//! IIWA_STATUS: the robot profile's limits (velocity, torque, position), the largest external torque, and how
//! still the arm stood after the brakes engaged and after the first fault mark.
class ArmScorer {
 public:
  explicit ArmScorer(const RobotDescription& robot) : robot_(robot) {}
  //! `still_from`: [us] robot time from which the arm is watched for standing still (-1: not yet).
  void add(const juggler::iiwa_status_t& m, int64_t still_from, Summary& s);

 private:
  const RobotDescription& robot_;
  StillnessWindow braked_, still_;
};

//! SIM_EVENT against PLANNER_STATUS and BALL_TRUTH: catches (in a row), releases, drops; the planner's
//! predicted catch points against the true ball at their instants; each release's velocity and time against
//! the throw planned for it.
class CatchScorer {
 public:
  //! `drops_seen`: the planner's run total of balls it saw fall past the hand (a new one breaks the run).
  void add_planner(const juggler::planner_status_t& m, long drops_seen, Summary& s);
  void add_truth(const juggler::ball_truth_t& m);
  void add_event(const juggler::sim_event_t& m, Summary& s, Counters& c);
  void finish(Summary& s) const;

 private:
  void score_release(const juggler::sim_event_t& m);
  juggler::planner_status_t planner_{};
  bool have_planner_ = false;
  int consecutive_ = 0;
  double catch_err_sq_ = 0, release_err_sq_ = 0;
  long catch_err_n_ = 0, release_err_n_ = 0;
  std::vector<double> release_late_ms_;
  int64_t scored_catch_utime_ = -1;
};

//! CONTROLLER_STATUS: the controller's run totals.
class ControllerScorer {
 public:
  void add(const juggler::controller_status_t& m, Summary& s, Counters& c);

 private:
  RunTotals totals_;
};

//! IIWA_COMMAND as the logger received it: the controller's period on the bus, the wall-clock interval
//! between the commands that answer consecutive statuses (the utime one status period on). Intervals that
//! span a status without its command (missed, or the arm not commanded) are left out; so is the stop at the
//! end of a run. In lockstep the intervals are the simulation's pace.
class CommandPeriodScorer {
 public:
  void add(int64_t utime, int64_t logged_us);
  void finish(Summary& s) const;

 private:
  int64_t last_utime_ = -1, last_logged_us_ = 0, period_us_ = 0;
  std::vector<double> intervals_us_;
};

//! PLANNER_STATUS: solve times and the planner's run totals; returns the run total of drops it saw.
class PlannerScorer {
 public:
  long add(const juggler::planner_status_t& m, Summary& s, Counters& c);

 private:
  RunTotals totals_;
};

//! PERCEPTION_STATUS, BALL_STATE (source perception) and camera frames, scored against BALL_TRUTH.
class PerceptionScorer {
 public:
  explicit PerceptionScorer(std::vector<perception::CameraModel> cameras) : states_(std::move(cameras)) {}
  void add_status(const juggler::perception_status_t& m, Counters& c);
  void add_state(const juggler::ball_state_t& m, int64_t logged_us, Counters& c);
  void add_truth(const juggler::ball_truth_t& m) { states_.add_truth(m); }
  void add_frame(int64_t utime, int64_t logged_us) { states_.add_frame(utime, logged_us); }
  void finish(Summary& s);

 private:
  RunTotals totals_;
  StateScorer states_;
};

//! SIM_STATUS and IIWA_FRI_STATE: what the simulated robot rejected, dropped and ignored; its session and
//! brakes.
class SimScorer {
 public:
  void add_status(const juggler::sim_status_t& m, Summary& s, Counters& c);
  void add_fri(const juggler::fri_state_t& m, Summary& s, Counters& c);

 private:
  bool commanding_ = false;  //!< the session has been COMMANDING_ACTIVE
};

//! [ms] mean, standard deviation, p95 and maximum of release times after their planned instants.
ReleaseTiming release_timing(const std::vector<double>& late_ms);

}  // namespace juggler::run
