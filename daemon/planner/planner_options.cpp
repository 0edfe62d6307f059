#include "daemon/planner/planner_options.hpp"

#include <stdexcept>

#include "daemon/common/cli_checks.hpp"

namespace juggler::planner {

void add_planner_options(CLI::App& app, PlannerFlags* f) {
  app.add_option("--config", f->config, "planner configuration (configs/planner.yaml)");
  app.add_option("--robot", f->robot, "iiwa7 | iiwa14 (overrides the configuration)");
  app.add_option("--profile", f->profile, "manufacturer | seed");
  app.add_option("--gripper", f->gripper,
                 "gripper profile: wsg50 | seed | ideal (configs/robots/wsg50.yaml)");
  app.add_option("--ball-radius", f->ball_radius, "[m] ball radius (0: the configuration's)")
      ->check(juggler::cli::non_negative_finite());
  app.add_option("--ball-source", f->source, "truth | perception");
  app.add_option("--lcm-url", f->url, "LCM URL (default: LCM's)");
  app.add_option("--contact", f->contact,
                 "windows (finite finger speed) | instant (the seed's model); default: the configuration's");
  app.add_option("--balls", f->balls, "pattern balls (0: the configuration's)")->check(CLI::Range(0, 16));
  app.add_option("--apex", f->apex, "[m] pattern apex above the throw point")
      ->check(juggler::cli::non_negative_finite());
  app.add_option("--dwell", f->dwell, "[s] pattern dwell")->check(juggler::cli::non_negative_finite());
  app.add_option("--duration", f->duration, "[s] wall time to run (0: forever)")
      ->check(juggler::cli::non_negative_finite());
  app.add_flag("--launch", f->launch,
               "ask the cell for balls on BALL_FEED_REQUEST (the first once at the catch configuration)");
  app.add_flag("--lockstep-ack", f->ack,
               "answer every IIWA_STATUS with LOCKSTEP_ACK (participant 'planner')");
  app.add_option("--lockstep-lcm-url", f->lockstep_url,
                 "the lab bus for LOCKSTEP_ACK, joined only with --lockstep-ack (default: --lcm-url)");
}

PlannerSetup resolve_planner_setup(const PlannerFlags& f) {
  PlannerSetup s;
  load_planner_config(f.config, nullptr, &s.pc);
  if (!f.robot.empty()) s.pc.robot = f.robot;
  if (!f.profile.empty()) s.pc.profile = f.profile;
  if (!f.source.empty()) s.pc.ball_source = f.source;
  if (!f.url.empty()) s.pc.lcm_url = f.url;
  if (s.pc.ball_source != "truth" && s.pc.ball_source != "perception")
    throw std::invalid_argument("--ball-source must be truth or perception");
  load_planner_config(f.config, &s.cfg, nullptr, s.pc.profile);
  apply_contact_flag(&s.cfg, f.contact);
  if (f.balls > 0) s.cfg.pattern.balls = f.balls;
  if (f.apex > 0) s.cfg.pattern.apex_m = f.apex;
  if (f.dwell > 0) s.cfg.pattern.dwell_s = f.dwell;
  if (f.ball_radius > 0) set_ball_radius(&s.cfg, f.ball_radius);
  s.pc.launch_first_ball = s.pc.launch_first_ball || f.launch;
  s.robot = load_robot(s.pc.robot, s.pc.profile, f.gripper.empty() ? "wsg50" : f.gripper);
  s.opt = {f.ack, f.duration, f.lockstep_url};
  return s;
}

}  // namespace juggler::planner
