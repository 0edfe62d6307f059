// Keeps runs apart on one host: each run gets a private LCM port unless told a URL, and a run refuses a bus
// that already carries traffic (another run, or the orphans of one).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace juggler::launch {

//! True when no socket on this host is bound to UDP `port` (udpm binds the port; a bind without
//! SO_REUSEADDR fails while any LCM process listens on it).
bool udp_port_free(int port);

//! `udpm://239.255.76.67:PORT?ttl=0` with PORT, PORT + 1 (the lab bus) and PORT + 2 (the cameras) free, PORT
//! in [20000, 32000), chosen from `salt` (the pid, say) and checked with udp_port_free(). Throws
//! std::runtime_error when none of the range is free.
std::string private_lcm_url(unsigned salt);

//! The URL a run or launch uses: `explicit_url` when given, else $LCM_DEFAULT_URL when set, else a private
//! one. Sets $LCM_DEFAULT_URL to it, so that everything the run starts inherits it.
std::string choose_lcm_url(const std::string& explicit_url);

//! The environment variable that hands the lab bus's URL down, as $LCM_DEFAULT_URL hands the robot bus's.
constexpr const char* kLabUrlVariable = "JUGGLER_LAB_LCM_URL";

//! The lab bus of a run or launch (docs/tools.md "Two buses"): `explicit_url` when given, else
//! $JUGGLER_LAB_LCM_URL when set, else the next port beside `robot_url` (lcm_url::lab_beside). Sets the
//! variable to it.
std::string choose_lab_url(const std::string& explicit_url, const std::string& robot_url);
//! $JUGGLER_LAB_LCM_URL when set, else the port beside `robot_url`.
std::string lab_url_from_environment(const std::string& robot_url);

//! The environment variable that hands the camera port's URL down.
constexpr const char* kCameraUrlVariable = "JUGGLER_CAMERA_LCM_URL";

//! The robot bus's camera port of a run or launch (docs/tools.md "Two buses"): `explicit_url` when given,
//! else $JUGGLER_CAMERA_LCM_URL when set, else two ports above `robot_url` (lcm_url::cameras_beside). Sets
//! the variable to it.
std::string choose_camera_url(const std::string& explicit_url, const std::string& robot_url);
//! $JUGGLER_CAMERA_LCM_URL when set, else two ports above `robot_url`.
std::string camera_url_from_environment(const std::string& robot_url);

//! The channels that exist only because the world is simulated (SIM_STATUS, SIM_EVENT, SIM_CONTROL,
//! BALL_TRUTH, IIWA_FRI_STATE, LOCKSTEP_ACK): they ride on the lab bus, never the robot bus. The lab's
//! knowledge, kept on the lab's side: no robot-side process names them.
bool is_lab_channel(const std::string& channel);

//! Messages per channel heard on `url` within `listen_s` seconds (empty: a quiet bus).
std::map<std::string, long> bus_traffic(const std::string& url, double listen_s);

//! Throws std::runtime_error naming the channels when `url` already carries traffic.
void require_quiet_bus(const std::string& url, double listen_s = 0.5);
//! require_quiet_bus() on each distinct URL of `urls` (a run's robot bus, lab bus and camera port, which may
//! coincide).
void require_quiet_buses(const std::vector<std::string>& urls, double listen_s = 0.5);

}  // namespace juggler::launch
