// drake-iiwa-driver's safety limit on the estimated external torque: it exits when |tau_ext| of any joint
// exceeds --ext_trq_limit (60 Nm) x [1, 1, 1, 0.5, 0.2, 0.2, 0.1]. The simulator's emulated driver uses it,
// and run summaries report how close a run came to it.
#pragma once

#include "daemon/common/robot_description.hpp"

namespace juggler {

//! [Nm] the driver's default external-torque limits per joint.
inline JointVector drake_driver_ext_torque_limit_nm() {
  return (JointVector() << 60, 60, 60, 30, 12, 12, 6).finished();
}

}  // namespace juggler
