// Helpers for the in-process engine tests.
#pragma once

#include <gtest/gtest.h>

#include "sim/engine/engine.hpp"

namespace juggler::sim::test {

//! configs/sim.yaml with the robot loaded.
inline SimConfig default_config() { return load_sim_config_file(""); }

//! A hold command for the current status: latched positions, zero overlay (torque mode).
inline ArmCommand hold(const Engine& e, const JointVector& q) {
  ArmCommand c;
  c.utime = e.utime();
  c.has_positions = true;
  c.q_rad = q;
  c.has_torques = true;
  c.tau_nm.setZero();
  return c;
}

//! Answers every period with `hold` until COMMANDING_ACTIVE; returns the periods it took.
inline int activate(Engine& e, const JointVector& q, int max_periods = 2000) {
  for (int k = 0; k < max_periods; ++k) {
    e.submit_arm_command(hold(e, q));
    e.step_period();
    if (e.fri_state().session == Session::kCommandingActive) return k + 1;
  }
  return -1;
}

//! Steps n periods answering with the hold command.
inline void run_holding(Engine& e, const JointVector& q, int n) {
  for (int k = 0; k < n; ++k) {
    e.submit_arm_command(hold(e, q));
    e.step_period();
  }
}

//! Counts events of a type in a list.
inline int count(const std::vector<SimEvent>& ev, EventType t) {
  int n = 0;
  for (const auto& e : ev) n += e.type == t;
  return n;
}

}  // namespace juggler::sim::test
