// Loading configs/planner.yaml into PlannerConfig (core) and ProcessConfig (the juggler-planner process).
#pragma once

#include <string>

#include "daemon/common/config.hpp"
#include "daemon/planner/planner.hpp"

namespace juggler::planner {

//! Settings of the juggler-planner process (LCM side).
struct ProcessConfig {
  std::string robot = "iiwa7";           //!< robot name or path
  std::string profile = "manufacturer";  //!< limit profile
  std::string ball_source =
      "truth";          //!< BALL_STATE of this source: "truth" (relayed by the simulator) or "perception"
  std::string lcm_url;  //!< empty: LCM default
  double splice_lead_s = 0.01;     //!< [s] a new plan starts this long after the newest status
  double release_settle_s = 0.01;  //!< [s] wait after a release before trusting the ball state
  double max_future_s = 0.005;     //!< [s] ball states further ahead of the robot clock are rejected
  double max_age_s = 0.2;          //!< [s] older ball states are rejected
  double max_ball_speed_mps = 15;  //!< faster ball states are rejected
  double workspace_radius_m = 4;   //!< ball states farther from the base are rejected
  double status_period_s = 0.1;    //!< PLANNER_STATUS period
  bool launch_first_ball =
      false;  //!< ask for balls on BALL_FEED_REQUEST (the first once waiting at the catch pose)
  Eigen::Vector3d launch_offset_m{0.0, 0.25, -0.3};  //!< [m] launch point relative to the catch point
  //! [m] a catch is planned from a measured ball state (first catch, re-plan after a release) once the
  //! state's covariance puts its predicted catch point within this (1-sigma, worst axis; ground truth:
  //! always) ...
  double settle_sigma_m = 0.003;
  double settle_lead_s = 0.22;  //!< [s] ... or once the catch is this close (plan with what there is)
  double settle_first_lead_s =
      0.5;  //!< [s] the same for the first catch (from rest: the arm needs the flight)
  //! [m, m/s, m, m/s] spread of a thrown ball's flight about the planned one at its nominal catch: position
  //! and velocity across (x, y), then along z: a measured flight (perception) is combined with the planned
  //! one under it; 0: measured flights alone
  Eigen::Vector4d release_prior_sigma{0.003, 0.03, 0.015, 0.1};
  //! the same for a launched ball, at the launcher (the flight the planner asked for); 0: off
  Eigen::Vector4d launch_prior_sigma{0.005, 0.05, 0.005, 0.05};
  double refine_tolerance_m = 0.005;  //!< [m] re-plan a catch when newer ball states move its point this much
  double refine_min_lead_s = 0.12;    //!< [s] ... and the catch is at least this far ahead
  double refine_period_s = 0.03;      //!< [s] ... at most this often
  double relaunch_delay_s =
      0.5;                   //!< [s] after a drop (with launching on): stop, wait this long, launch again
  double launch_apex_m = 0;  //!< [m] apex of that launch above the catch point (0: the pattern apex)
};

//! Reads the file; throws ConfigError naming the key on a bad value or an unknown key. The comfortable
//! configurations are taken for `profile` (empty: the process profile, else "manufacturer").
void load_planner_config(const std::string& path, PlannerConfig* core, ProcessConfig* process,
                         const std::string& profile = "");

//! Switches the contact model; Instant also selects the seed's translational-only velocity task.
void set_contact_model(PlannerConfig* config, ContactModel model);
//! Applies a --contact flag: "windows", "instant", or "" (keep the config's); throws std::invalid_argument
//! otherwise.
void apply_contact_flag(PlannerConfig* config, const std::string& contact);

//! Sets the ball radius [m] (a scenario's ball size) and moves the catch opening and the grip target with the
//! ball so that the fingers keep the configured clearance and squeeze; throws std::invalid_argument if the
//! openings no longer fit the 110 mm stroke.
void set_ball_radius(PlannerConfig* config, double radius_m);

//! Path of configs/planner.yaml.
std::string default_planner_config();

}  // namespace juggler::planner
