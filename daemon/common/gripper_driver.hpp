// How a cell's WSG driver speaks of the finger opening on SCHUNK_WSG_COMMAND and SCHUNK_WSG_STATUS. The robot
// side plans and reasons in finger gap; drake-schunk-driver takes and reports the WSG's base separation (the gap
// plus the jaws' offset: ~110 mm fully open with the hard fingers, ~103 mm between them), and reports the force
// negated unless the fingers are opening. The simulator's ideal WSG speaks in finger gap (offset 0).
#pragma once

#include "config.hpp"

namespace juggler {

//! Section `gripper` of a cell's configuration (configs/controller.yaml, configs/cells/<cell>.yaml).
struct GripperDriverConfig {
  double base_offset_mm = 0;  //!< [mm] driver position minus finger gap
  //! [ms] gripper commands go out this long before their time: a driver that picks a command up at its next
  //! loop pass (drake-schunk-driver: 0-50 ms late) then acts within +-lead of it when lead is half its loop
  double command_lead_ms = 0;

  double to_driver_mm(double gap_mm) const { return gap_mm + base_offset_mm; }
  double to_gap_mm(double driver_mm) const { return driver_mm - base_offset_mm; }
};

//! Reads section `gripper` ({base_offset_mm, command_lead_ms}); throws ConfigError naming the key.
inline GripperDriverConfig load_gripper_driver_config(const ConfigNode& n) {
  n.check_keys({"base_offset_mm", "command_lead_ms"});
  GripperDriverConfig c;
  c.base_offset_mm = n["base_offset_mm"].as_double();
  if (!(c.base_offset_mm >= 0 && c.base_offset_mm <= 50)) n["base_offset_mm"].fail("must be in [0, 50] mm");
  c.command_lead_ms = n["command_lead_ms"].as_double();
  if (!(c.command_lead_ms >= 0 && c.command_lead_ms <= 100)) n["command_lead_ms"].fail("must be in [0, 100] ms");
  return c;
}

}  // namespace juggler
