#include "sim/engine/engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace juggler::sim {
namespace {

bool finite(const JointVector& v) { return v.allFinite(); }

std::string fmt(double x, int prec = 3) {
  std::ostringstream s;
  s.precision(prec);
  s << std::fixed << x;
  return s.str();
}

// The robot's FRI session under drake-iiwa-driver: the driver answers every FRI packet itself, so the session
// needs no LCM command to become active and has no command timeout; its start guard is the driver's.
FriConfig session_config(const SimConfig& cfg) {
  FriConfig f = cfg.fri;
  if (cfg.driver.model == DriverModel::kDrake) f.start_guard_s = 0;
  return f;
}

}  // namespace

Engine::Engine(const SimConfig& cfg)
    : cfg_(cfg),
      m_(build_model(cfg.robot, cfg.model)),
      d_(mj_makeData(m_.get())),
      ix_(index_model(m_.get(), cfg.model.balls.count, cfg.model.cameras)),
      session_(session_config(cfg)),
      driver_(cfg.driver, cfg.robot.lower(), cfg.robot.upper()),
      wsg_driver_(cfg.wsg_driver) {
  substeps_ = static_cast<int>(std::lround(cfg_.clock.period_us * 1e-6 / m_->opt.timestep));
  if (substeps_ < 1) throw std::invalid_argument("sim: the FRI period is shorter than the timestep");
  const int nb = cfg_.model.balls.count;
  ball_contact_prev_.assign(nb * nb, 0);
  ball_contact_now_.assign(nb * nb, 0);
  geom_ball_.assign(m_->ngeom, -1);
  for (int i = 0; i < nb; ++i) geom_ball_[ix_.ball_geom[i]] = i;
  reset_state();
}

JointVector Engine::arm_q() const {
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) q(i) = d_->qpos[ix_.arm_qpos[i]];
  return q;
}

JointVector Engine::arm_qd() const {
  JointVector qd;
  for (int i = 0; i < kNumJoints; ++i) qd(i) = d_->qvel[ix_.arm_dof[i]];
  return qd;
}

Eigen::Vector3d Engine::ball_pos(int i) const {
  const mjtNum* p = d_->qpos + ix_.ball_qpos[i];
  return {p[0], p[1], p[2]};
}

Eigen::Vector3d Engine::ball_vel(int i) const {
  const mjtNum* v = d_->qvel + ix_.ball_dof[i];  // free joint: linear velocity in the world frame first
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d Engine::grasp_point() const {
  const mjtNum* p = d_->site_xpos + 3 * ix_.grasp_site;
  return {p[0], p[1], p[2]};
}

Eigen::Vector3d Engine::grasp_velocity() const {
  return (grasp_point() - grasp_prev_) / (cfg_.clock.period_us * 1e-6);
}

void Engine::reset_state() {
  mj_resetData(m_.get(), d_.get());
  for (int i = 0; i < kNumJoints; ++i) d_->qpos[ix_.arm_qpos[i]] = cfg_.initial_q_rad(i);
  const double half = 0.5e-3 * cfg_.wsg.initial_opening_mm;
  for (int k = 0; k < 2; ++k) d_->qpos[ix_.finger_qpos[k]] = half;
  wsg_path_ = FingerPath{half, 0, false};
  wsg_move_ =
      WsgMove{cfg_.wsg.initial_opening_mm, cfg_.wsg.initial_force_n, cfg_.robot.gripper.motion.speed_mm_s};
  wsg_driver_.restart();  // the gripper's driver process starts with the cell (it homes first)
  finger_force_ = {0, 0};
  mj_forward(m_.get(), d_.get());
  grasp_prev_ = grasp_point();
  rng_.seed(cfg_.seed);
  fault_rng_.seed(cfg_.seed ^ 0xFA017FA017ull);

  balls_.clear();
  track_.assign(cfg_.model.balls.count, BallTrack());
  for (int i = 0; i < cfg_.model.balls.count; ++i) {
    BallState b;
    b.id = i;
    b.radius_m = cfg_.model.balls.radius_m;
    b.pos = ball_pos(i);
    balls_.push_back(b);
  }
  std::fill(ball_contact_prev_.begin(), ball_contact_prev_.end(), 0);
  arm_floor_prev_ = false;

  q_hold_ = arm_q();
  q_prev_status_ = q_hold_;
  cmd_ = ArmCommand();
  cmd_.q_rad = q_hold_;
  cmd_fresh_ = false;
  tau_overlay_.setZero();
  std::array<double, 2> fg{};
  tau_motor_ = gravity_torque(fg);
  session_.reset(utime_);
  driver_.restart();  // a fresh cell: the driver (re)started with it
  driver_cmd_ = DriverCommand();
  driver_cmd_.q_rad = q_hold_;
  update_status();
}

JointVector Engine::gravity_torque(std::array<double, 2>& finger_gravity) {
  // g(q) of the arm and the gripper from MuJoCo's position stage (mj_step1 / mj_forward): for a joint of
  // body b, gravity acts on b's subtree at its centre of mass, so g_j = -axis . ((com - anchor) x m g)
  // (hinge) or -axis . (m g) (slide). The balls are separate trees: a held ball's weight is not compensated.
  auto joint_gravity = [&](int body, int jnt) {
    const mjtNum* axis = d_->xaxis + 3 * jnt;
    const double mass = m_->body_subtreemass[body];
    const Eigen::Vector3d f(mass * m_->opt.gravity[0], mass * m_->opt.gravity[1], mass * m_->opt.gravity[2]);
    const Eigen::Vector3d a(axis[0], axis[1], axis[2]);
    if (m_->jnt_type[jnt] == mjJNT_SLIDE) return -a.dot(f);
    const mjtNum* c = d_->subtree_com + 3 * body;
    const mjtNum* p = d_->xanchor + 3 * jnt;
    return -a.dot(Eigen::Vector3d(c[0] - p[0], c[1] - p[1], c[2] - p[2]).cross(f));
  };
  JointVector g;
  for (int i = 0; i < kNumJoints; ++i)
    g(i) = joint_gravity(ix_.arm_body[i], m_->body_jntadr[ix_.arm_body[i]]);
  for (int k = 0; k < 2; ++k) {
    const int jnt = m_->dof_jntid[ix_.finger_dof[k]];
    finger_gravity[k] = joint_gravity(m_->jnt_bodyid[jnt], jnt);
  }
  return g;
}

std::string Engine::submit_arm_command(const ArmCommand& cmd) {
  last_ignored_ = Ignored::kNo;
  if (!cmd.has_positions && !cmd.has_torques) return "empty command (no positions, no torques)";
  if (emulates_driver()) {
    // drake-iiwa-driver compares a command's utime with nothing, clamps positions inside the ranges and
    // limits no torque; what it cannot pass on (a non-finite value) is refused here as FRI would.
    if (cmd.has_positions && !finite(cmd.q_rad)) return "non-finite joint_position";
    if (cmd.has_torques && !finite(cmd.tau_nm)) return "non-finite joint_torque";
    if (!driver_.running()) return "the iiwa driver has exited (" + driver_.exit_reason() + ")";
    if (!driver_.on_command(utime_, cmd)) {
      driver_exited();
      return "the iiwa driver exited: " + driver_.exit_reason();
    }
    return "";
  }
  if (cmd.utime < 0 || cmd.utime > utime_)
    return "utime " + std::to_string(cmd.utime) + " is not a status time (now " + std::to_string(utime_) +
           ")";
  if (cmd.has_positions) {
    if (!finite(cmd.q_rad)) return "non-finite joint_position";
    for (int i = 0; i < kNumJoints; ++i) {
      const auto& j = cfg_.robot.joints[i];
      const double m = cfg_.fri.position_margin_rad;
      if (cmd.q_rad(i) < j.lower_rad - m || cmd.q_rad(i) > j.upper_rad + m)
        return "joint_position[" + std::to_string(i) + "] = " + fmt(cmd.q_rad(i)) + " rad outside [" +
               fmt(j.lower_rad) + ", " + fmt(j.upper_rad) + "]";
    }
  }
  if (cmd.has_torques && !finite(cmd.tau_nm)) return "non-finite joint_torque";
  if (utime_ - cmd.utime > static_cast<int64_t>(cfg_.fri.command_max_age_ms * 1000)) {
    // The robot takes a command for the cycle it answers: one computed from a status this old (a client that
    // stalled and is answering its backlog) would drive today's arm with yesterday's state. Not a fresh
    // command: it neither keeps the session commanding nor restarts it.
    last_ignored_ = Ignored::kLate;
    return "late: answers the status of " + std::to_string((utime_ - cmd.utime) / 1000) +
           " ms ago (fri.command_max_age_ms " + fmt(cfg_.fri.command_max_age_ms, 0) + ")";
  }
  if (cmd.utime == last_answered_utime_ && !session_.latched()) {
    // One client answers each status once: a second answer is a second commander (a forged or stray client).
    // Obeying either would let the stranger drive the arm; the robot brakes and stays braked until a reset.
    std::string detail =
        "second commander: two IIWA_COMMANDs answered the status of t = " + fmt(cmd.utime * 1e-6, 3) +
        " s (another process is commanding the arm)";
    latch_fault(Fault::kSecondCommander, detail);
    std::fprintf(stderr, "juggler-sim: FAULT %s\n", detail.c_str());
    return detail;
  }
  std::string why =
      session_.on_command(utime_, cmd.has_torques ? CommandMode::kTorque : CommandMode::kPosition);
  if (!why.empty()) {
    if (why.rfind("start guard", 0) == 0) last_ignored_ = Ignored::kStartGuard;
    return why;
  }
  last_answered_utime_ = cmd.utime;
  cmd_ = cmd;
  cmd_fresh_ = true;
  return "";
}

std::string Engine::submit_wsg_command(const WsgCommand& cmd) {
  const auto& g = cfg_.robot.gripper;
  if (!std::isfinite(cmd.target_mm) || !std::isfinite(cmd.force_n))
    return "non-finite target_position_mm or force";
  if (emulates_wsg_driver()) {
    // drake-schunk-driver checks nothing (it caps the target at the stroke and takes |force|, capped at the
    // overdrive force); what it cannot pass on (a non-finite value) is refused above. A homing driver is not
    // yet subscribed: the command is lost, not refused.
    if (!wsg_driver_.on_command(cmd)) ++wsg_commands_lost_;
    return "";
  }
  if (cmd.target_mm < g.stroke_min_mm || cmd.target_mm > g.stroke_max_mm)
    return "target_position_mm " + fmt(cmd.target_mm, 1) + " outside [" + fmt(g.stroke_min_mm, 0) + ", " +
           fmt(g.stroke_max_mm, 0) + "]";
  if (cmd.force_n < 0 || cmd.force_n > g.force_max_n)
    return "force " + fmt(cmd.force_n, 1) + " N outside [0, " + fmt(g.force_max_n, 0) + "]";
  wsg_move_ = WsgMove{cmd.target_mm, cmd.force_n, g.motion.speed_mm_s};  // the profile's full speed
  return "";
}

void Engine::lock_arm() {
  for (int i = 0; i < kNumJoints; ++i) {
    d_->qpos[ix_.arm_qpos[i]] = q_hold_(i);
    d_->qvel[ix_.arm_dof[i]] = 0;
  }
}

void Engine::driver_exited() {
  const std::string detail = "iiwa driver exited: " + driver_.exit_reason();
  std::fprintf(stderr, "juggler-sim: %s\n", detail.c_str());
  latch_fault(Fault::kDriverExited, detail);
}

JointVector Engine::app_damping() const {
  JointVector d;
  for (int i = 0; i < kNumJoints; ++i) {
    const int dof = ix_.arm_dof[i];
    const double m = d_->qM[m_->dof_Madr[dof]];  // joint-space inertia, diagonal entry
    d(i) = cfg_.driver.app_damping_ratio * 2 * std::sqrt(cfg_.driver.app_stiffness_nm_rad(i) * m);
  }
  return d;
}

void Engine::apply_arm_control(const JointVector& g) {
  const JointVector q = arm_q(), qd = arm_qd();
  JointVector K, D, qset = cmd_.has_positions ? cmd_.q_rad : q_hold_;
  tau_overlay_.setZero();
  if (emulates_driver()) {
    qset = driver_cmd_.q_rad;
    switch (cfg_.driver.app) {
      case KukaApp::kTorqueOnly:
        K = D = JointVector::Zero();
        tau_overlay_ = driver_cmd_.tau_nm;
        break;
      case KukaApp::kTorque:
        K = cfg_.driver.app_stiffness_nm_rad;
        D = app_damping();
        tau_overlay_ = driver_cmd_.tau_nm;
        break;
      case KukaApp::kPosition:
        K = cfg_.fri.position_stiffness_nm_rad;
        D = cfg_.fri.position_damping_nms_rad;
        break;
    }
  } else if (fri_state().mode == CommandMode::kTorque) {
    K = cmd_.has_positions ? cfg_.fri.stiffness_nm_rad : JointVector::Zero();
    D = cfg_.fri.damping_nms_rad;
    tau_overlay_ = cmd_.tau_nm;
  } else {
    K = cfg_.fri.position_stiffness_nm_rad;
    D = cfg_.fri.position_damping_nms_rad;
  }
  const JointVector limit = cfg_.robot.profile.torque_nm;
  JointVector tau = K.cwiseProduct(qset - q) - D.cwiseProduct(qd) + g + tau_overlay_;
  tau_motor_ = tau.cwiseMax(-limit).cwiseMin(limit);
  for (int i = 0; i < kNumJoints; ++i) d_->qfrc_applied[ix_.arm_dof[i]] = tau_motor_(i);
}

void Engine::apply_wsg_control(const std::array<double, 2>& finger_gravity) {
  const auto& g = cfg_.robot.gripper;
  const double dt = m_->opt.timestep;
  const double target =
      std::clamp(0.5e-3 * wsg_move_.target_gap_mm, 0.5e-3 * g.stroke_min_mm, 0.5e-3 * g.stroke_max_mm);
  const double force = std::clamp(wsg_move_.force_n, g.force_min_n, g.motion.force_max_n);
  // The gripper profile's reference (a trapezoidal path at the move's speed, or the target itself), tracked
  // by its servo; one motor: the servo acts on the mean half opening, the coupling (an equality) keeps them
  // symmetric.
  wsg_path_.step(g.motion, target, std::max(wsg_move_.speed_mm_s, g.speed_min_mm_s), dt);
  const double h = 0.5 * (d_->qpos[ix_.finger_qpos[0]] + d_->qpos[ix_.finger_qpos[1]]);
  const double v = 0.5 * (d_->qvel[ix_.finger_dof[0]] + d_->qvel[ix_.finger_dof[1]]);
  const double f = wsg_path_.force(g.motion, h, v, force);
  for (int k = 0; k < 2; ++k) {
    finger_force_[k] = f;
    d_->qfrc_applied[ix_.finger_dof[k]] = f + finger_gravity[k];
  }
}

void Engine::latch_fault(Fault f, const std::string& detail) {
  session_.fault(f, detail);
  q_hold_ = arm_q();
  lock_arm();
  emit(EventType::kFault, -1, -1, grasp_point(), Eigen::Vector3d::Zero(), detail);
  emit(EventType::kBrakes, -1, -1, grasp_point(), Eigen::Vector3d::Zero(), "engaged: " + detail);
}

void Engine::check_speed_fault() {
  const JointVector qd = arm_qd();
  for (int i = 0; i < kNumJoints; ++i) {
    const double lim = cfg_.fri.speed_fault_factor * cfg_.robot.profile.velocity_rad_s(i);
    if (std::abs(qd(i)) > lim) {
      const std::string detail =
          "joint " + std::to_string(i + 1) + " speed " + fmt(std::abs(qd(i)), 2) + " rad/s > " + fmt(lim, 2);
      latch_fault(Fault::kJointSpeed, detail);
      return;
    }
  }
}

void Engine::physics_substep() {
  if (session_.brakes()) lock_arm();
  mj_step1(
      m_.get(),
      d_.get());  // positions and velocities: kinematics, com, subtree masses (Euler: step1+step2 = step)
  std::array<double, 2> fg{};
  const JointVector g = gravity_torque(fg);
  if (session_.brakes()) {
    tau_motor_ = g;  // the joint torque sensors read the gravity load the brakes hold
    tau_overlay_.setZero();
    for (int i = 0; i < kNumJoints; ++i) d_->qfrc_applied[ix_.arm_dof[i]] = g(i);
  } else {
    apply_arm_control(g);
  }
  apply_wsg_control(fg);
  mj_step2(m_.get(), d_.get());
  ++steps_;
  if (session_.brakes())
    lock_arm();
  else
    check_speed_fault();
  scan_contacts();
}

void Engine::step_period() {
  if (emulates_driver() && driver_.running())  // the driver answers every FRI packet, LCM command or not
    session_.on_command(
        utime_, cfg_.driver.app == KukaApp::kPosition ? CommandMode::kPosition : CommandMode::kTorque);
  const bool fresh = emulates_driver() ? driver_.running() : cmd_fresh_;
  const auto tr = session_.update(utime_, fresh);
  cmd_fresh_ = false;
  if (tr.activated) {
    q_hold_ = arm_q();
    if (emulates_driver()) driver_.on_commanding_entered(q_hold_);
    emit(EventType::kSession, -1, -1, grasp_point(), Eigen::Vector3d::Zero(), "COMMANDING_ACTIVE");
    emit(EventType::kBrakes, -1, -1, grasp_point(), Eigen::Vector3d::Zero(), "released");
  }
  if (tr.timed_out) {
    q_hold_ = arm_q();
    emit(EventType::kSession, -1, -1, grasp_point(), Eigen::Vector3d::Zero(),
         "MONITORING_READY: " + fri_state().fault_detail);
    emit(EventType::kBrakes, -1, -1, grasp_point(), Eigen::Vector3d::Zero(),
         "engaged: command timeout (" + fri_state().fault_detail + ")");
  }
  if (emulates_driver() && session_.active()) driver_cmd_ = driver_.command(utime_, arm_q());
  for (auto& t : track_) t.touch_left = t.touch_right = t.touch_floor = t.touch_arm = false;
  std::fill(ball_contact_now_.begin(), ball_contact_now_.end(), 0);
  grasp_prev_ = grasp_point();
  for (int s = 0; s < substeps_; ++s) physics_substep();
  utime_ += cfg_.clock.period_us;
  mj_kinematics(m_.get(), d_.get());  // positions of the new state (sites, geoms) for events and status
  update_balls();
  check_arm_floor();
  update_status();
}

void Engine::update_status() {
  const JointVector q = arm_q();
  const double dt = cfg_.clock.period_us * 1e-6;
  arm_status_.utime = utime_;
  arm_status_.q_rad = q;
  arm_status_.qd_est_rad_s = (q - q_prev_status_) / dt;
  q_prev_status_ = q;
  const bool active = session_.active();
  arm_status_.q_commanded_rad = active && cmd_.has_positions ? cmd_.q_rad : q_hold_;
  if (emulates_driver()) arm_status_.q_commanded_rad = active ? driver_cmd_.q_rad : q_hold_;
  const auto session = session_.state().session;
  arm_status_.ipo_valid = session == Session::kCommandingWait || session == Session::kCommandingActive;
  arm_status_.tau_measured_nm = -tau_motor_;
  arm_status_.tau_commanded_nm = -tau_overlay_;
  for (int i = 0; i < kNumJoints; ++i) arm_status_.tau_external_nm(i) = d_->qfrc_constraint[ix_.arm_dof[i]];
  if (emulates_driver() && driver_.running()) {
    // Through the driver: host-clock utime (-1 while its filter settles), its filtered velocity, its safety
    // check.
    const bool safe = driver_.on_robot_state(utime_, q, arm_status_.tau_external_nm);
    arm_status_.utime = driver_.status_utime();
    arm_status_.qd_est_rad_s = driver_.velocity();
    if (!safe) driver_exited();
  }

  update_wsg_status();
}

void Engine::update_wsg_status() {
  const double hl = d_->qpos[ix_.finger_qpos[0]], hr = d_->qpos[ix_.finger_qpos[1]];
  GripperState g;
  g.gap_mm = 1e3 * (hl + hr);
  g.speed_mm_s = 1e3 * (d_->qvel[ix_.finger_dof[0]] + d_->qvel[ix_.finger_dof[1]]);
  g.force_n = std::max(0.0, -0.5 * (finger_force_[0] + finger_force_[1]));
  if (!emulates_wsg_driver()) {
    wsg_status_ = WsgStatus{utime_, g.gap_mm, g.force_n, g.speed_mm_s};
    wsg_status_due_ = utime_ % cfg_.clock.wsg_status_period_us < cfg_.clock.period_us;
    return;
  }
  // The driver's pass at this instant: it has heard every command that arrived before it, sends the gripper a
  // move (applied from this period on) and publishes what the gripper last pushed.
  const WsgDriver::Pass p = wsg_driver_.step(utime_, g);
  if (p.moved) wsg_move_ = p.move;
  wsg_status_due_ = p.ran;
  if (p.ran) wsg_status_ = p.status;
}

std::vector<SimEvent> Engine::take_events() {
  std::vector<SimEvent> out;
  out.swap(events_);
  return out;
}

void Engine::emit(EventType type, int ball, int other, const Eigen::Vector3d& pos, const Eigen::Vector3d& vel,
                  const std::string& detail) {
  SimEvent e;
  e.utime = utime_;
  e.type = type;
  e.ball_id = ball;
  e.other_id = other;
  e.pos = pos;
  e.vel = vel;
  e.detail = detail;
  events_.push_back(std::move(e));
}

}  // namespace juggler::sim
