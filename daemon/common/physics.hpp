// Physical constants of the world every process and the simulator share.
#pragma once

namespace juggler {

constexpr double kGravity = 9.81;  //!< [m/s^2] along -z of the world

}  // namespace juggler
