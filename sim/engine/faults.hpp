// Fault knobs of the simulator (configs/sim.yaml section `faults`, docs/sim.md "Faults"): seeded packet
// drops on IIWA_STATUS / IIWA_COMMAND and a seeded perturbation of each ball's velocity at its RELEASE.
// Pure functions; no LCM, no wall clock.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>

namespace juggler::sim {

//! What to inject; all off (0) by default.
struct FaultConfig {
  double drop_status_fraction = 0;    //!< share of IIWA_STATUS packets not sent, 0..1
  double drop_command_fraction = 0;   //!< share of IIWA_COMMAND packets received and ignored, 0..1
  double release_velocity_sigma = 0;  //!< relative std dev of the release velocity (0.02 = 2 % of the speed)
};

//! Packet streams that can be dropped (each has its own deterministic sequence).
enum class DropStream : std::uint8_t { kStatus = 1, kCommand = 2 };

//! Seeded, stateless drop decision for the packet of `utime` on `stream`: the same (seed, stream, utime)
//! always gives the same answer, whatever arrives in between; true for about `fraction` of the utimes.
bool drop_packet(std::uint64_t seed, DropStream stream, std::int64_t utime, double fraction);

//! Velocity change at a release: each component N(0, (sigma |v|)^2), from `rng` (isotropic, relative).
Eigen::Vector3d release_perturbation(const Eigen::Vector3d& vel_mps, double sigma, std::mt19937_64& rng);

}  // namespace juggler::sim
