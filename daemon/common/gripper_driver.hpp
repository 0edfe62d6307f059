// How a cell's WSG driver speaks of the finger opening on SCHUNK_WSG_COMMAND and SCHUNK_WSG_STATUS. The robot
// side plans and reasons in finger gap; drake-schunk-driver takes and reports the WSG's base separation (the
// gap plus the jaws' offset: ~110 mm fully open with the hard fingers, ~103 mm between them), and reports the
// force negated unless the fingers are opening. The simulator's ideal WSG speaks in finger gap (offset 0).
#pragma once

#include "daemon/common/config.hpp"

namespace juggler {

//! Section `gripper` of a cell's configuration (configs/controller.yaml, configs/cells/<cell>.yaml).
struct GripperDriverConfig {
  double base_offset_mm = 0;  //!< [mm] driver position minus finger gap
  //! [ms] the driver's loop period: it picks a command up at its next pass (drake-schunk-driver: 0-50 ms late
  //! at its stock 50 ms); 0 for a driver that takes a command at once
  double driver_loop_ms = 0;

  //! [ms] gripper commands go out this long before their time: half the driver's loop, so that a command
  //! acts within +-lead of its time, centred on it
  double command_lead_ms() const { return 0.5 * driver_loop_ms; }

  double to_driver_mm(double gap_mm) const { return gap_mm + base_offset_mm; }
  double to_gap_mm(double driver_mm) const { return driver_mm - base_offset_mm; }
};

//! Accepted loop periods [ms]: 0 (no loop) up to a second.
inline bool valid_driver_loop_ms(double ms) { return ms >= 0 && ms <= 1000; }

//! Reads section `gripper` ({base_offset_mm, driver_loop_ms}); throws ConfigError naming the key.
inline GripperDriverConfig load_gripper_driver_config(const ConfigNode& n) {
  n.check_keys({"base_offset_mm", "driver_loop_ms"});
  GripperDriverConfig c;
  c.base_offset_mm = n["base_offset_mm"].as_double();
  if (!(c.base_offset_mm >= 0 && c.base_offset_mm <= 50)) n["base_offset_mm"].fail("must be in [0, 50] mm");
  c.driver_loop_ms = n["driver_loop_ms"].as_double();
  if (!valid_driver_loop_ms(c.driver_loop_ms))
    n["driver_loop_ms"].fail("must be in [0, 1000] ms (0: no loop)");
  return c;
}

}  // namespace juggler
