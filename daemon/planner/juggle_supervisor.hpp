// The juggle supervisor: the planner's phase machine as a plain step(input) -> outputs. It is told what a
// real cell's bus says (the arm's clock, the controller's state, ball states) and answers with the plans to
// send and the balls it would like fed; it owns the planner core and the ball book, and knows no LCM. A drop
// is decided from the ball states (a ball that fell past the hand), not told.
//
// Phases: wait for the controller to hold the arm, move to the catch configuration and open the gripper, wait
// for a ball seen falling toward the hand, then juggle: after every release re-plan from the measured ball,
// refine a catch when newer states move it, learn the release's systematic error. Every plan ends at rest
// (catch the next ball nominally, then stop and hold), so a failed re-plan leaves a safe plan in force.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "daemon/planner/ball_book.hpp"
#include "daemon/planner/planner.hpp"
#include "daemon/planner/planner_config.hpp"

namespace juggler::planner {

enum class Phase { WaitStatus, MovingToCatch, Waiting, Juggling, Stopped };
const char* phase_name(Phase p);

//! Inputs, one per bus message that concerns the supervisor.
struct ArmClock {
  int64_t utime = 0;  //!< [us] the newest IIWA_STATUS's robot clock
};
struct ControllerReport {
  bool active = false, holding = false;  //!< lifecycle ACTIVE; mode HOLD
  bool robot_commanding = false;  //!< the robot follows the controller's commands (brakes off, no fault)
  bool q_finite = false;
  JointVector q = JointVector::Zero();  //!< [rad] the controller's desired position
  long long activations = 0;
  int64_t plans_rejected = 0;
  int64_t rejected_plan_id = -1;
  std::string last_rejection, last_message_rejection;
};
struct BallsSeen {
  std::vector<BallObservation> balls;
};
using SupervisorInput = std::variant<ArmClock, ControllerReport, BallsSeen>;

//! A plan to send (ids increase from 1), and a ball the planner would like fed to it: from `from` with
//! velocity `v` now (a ball launcher's or a person's job; the planner catches whatever ball comes).
struct PlanToSend {
  int64_t id = 0;
  Plan plan;
  std::string what;
};
struct FeedRequest {
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  std::string what;  //!< "first ball", "ball 2 of 2 onto the pattern"
};
//! What one step asks for: feed requests first, then plans, in order.
struct SupervisorOutputs {
  std::vector<FeedRequest> feeds;
  std::vector<PlanToSend> plans;
};

//! What PLANNER_STATUS reports.
struct SupervisorStatus {
  std::string pattern;  //!< "<balls> ball(s), <apex> m (<phase>)"
  int balls = 0;
  int64_t plans = 0, failures = 0, ball_states_rejected = 0;
  int64_t drops_seen = 0;        //!< balls seen to fall past the hand while juggling
  std::vector<double> solve_ms;  //!< the newest (up to 1000), oldest first
  double next_catch_s = 0;
  int next_catch_ball = -1;
  Eigen::Vector3d next_catch_p = Eigen::Vector3d::Zero();
  bool to_release = false;  //!< a ball in the hand is to be thrown at next_release_s with next_release_v
  double next_release_s = 0;
  int next_release_ball = -1;
  Eigen::Vector3d next_release_v = Eigen::Vector3d::Zero();
  std::array<double, 3> margins{1, 1, 1};  //!< velocity, acceleration, torque of the newest re-plan
  std::string last_message;
};

class JuggleSupervisor {
 public:
  //! Designs the pattern (choose_pattern) and starts waiting for the arm.
  JuggleSupervisor(const RobotDescription& robot, const PlannerConfig& cfg, const ProcessConfig& pc);

  SupervisorOutputs step(const SupervisorInput& in);
  SupervisorStatus status() const;
  Phase phase() const { return phase_; }
  const Nominal& nominal() const { return pl_.nominal(); }

 private:
  void on(const ArmClock& in);
  void on(const ControllerReport& in);
  void on(const BallsSeen& in);
  void dropped(int id, const std::string& detail);

  double now() const { return utime_ * 1e-6; }
  double splice_time() const;
  void on_rejected(int64_t id);
  void begin_again(const std::string& why);
  void start_over();
  int ball_in_hand();
  void rethrow(int id);
  void learn_aim(const Eigen::Vector3d& offset_m);
  double launch_apex() const;
  ThrowSolution launch_flight() const;
  void feed_onto_pattern();
  void launch();
  void publish(const Plan& p, const std::string& what);
  void stop_here(const std::string& why);
  bool holding_at(double t) const { return !current_.pieces.empty() && current_.holding_at(t); }
  void plan_catch(int id, double t_catch, const char* what);
  void schedule_launch(double t_catch_s);
  void step_phase();
  void step_waiting();
  void step_juggling();

  Planner pl_;
  PatternSpec pattern_;  //!< the pattern designed at start (its dwell may be the chosen one)
  PlannerConfig cfg_;    //!< as configured (the gripper, the ball, the aim gain)
  ProcessConfig pc_;
  BallBook book_;
  SupervisorOutputs* out_ = nullptr;  //!< of the step in progress
  int64_t utime_ = 0;
  bool robot_commanding_ = false, have_ctrl_ = false, ctrl_active_ = false, ctrl_holding_ = false;
  long long ctrl_activations_ = -1;  //!< CONTROLLER_STATUS activations seen last
  int64_t ctrl_rejected_ = -1;
  JointVector ctrl_q_ = JointVector::Zero();
  Phase phase_ = Phase::WaitStatus;
  double relaunch_at_s_ = -1, last_refine_s_ = -1;
  int relaunches_ = 0;
  int in_play_ = 0;          //!< balls launched and not dropped since the (re)start
  std::set<int> thrown_;     //!< balls this hand has thrown since the (re)start
  double launch_at_s_ = -1;  //!< [s] launch the next ball of a several-ball pattern then (-1: none due)
  Plan current_;
  std::map<long long, Plan> sent_;  //!< the newest sent plans by id (a rejected one is spliced around)
  bool resplice_ = false;
  double rethrow_after_s_ = 0;  //!< [s] a throw from the hand that failed is tried again after this
  int aim_pending_ = -1;        //!< ball whose measured flight corrects the aim just before its catch
  int64_t plans_ = 0, failures_ = 0, drops_seen_ = 0;
  std::deque<double> solve_ms_;
  std::string last_message_, pattern_name_;
  int expected_ball_ = -1, released_ball_ = -1, attempted_ball_ = -1;
  double attempted_s_ = -1;
  double next_catch_s_ = 0, release_s_ = -1, release_end_s_ = INFINITY, replanned_for_ = -2;
  Eigen::Vector3d next_catch_p_ = Eigen::Vector3d::Zero();
  std::array<double, 3> margins_{1, 1, 1};
};

}  // namespace juggler::planner
