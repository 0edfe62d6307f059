// The LCM URLs every process and tool agree on: LCM's default group, a private port on it, and a udpm URL
// with a bigger kernel receive buffer; the lab bus and the camera port beside the robot bus. Pure string work
// (no LCM).
#pragma once

#include <string>

namespace juggler::lcm_url {

constexpr const char* kGroup = "239.255.76.67";  //!< LCM's default multicast group
constexpr int kDefaultPort = 7667;               //!< LCM's default port

//! udpm on LCM's group at `port`, ttl 0 (this host only).
std::string on_port(int port);
//! $LCM_DEFAULT_URL when set and not empty, else LCM's default (on_port(kDefaultPort)).
std::string default_url();
//! `url` (empty: default_url()) with `recv_buf_size=bytes` added when it is udpm and names none.
std::string with_receive_buffer(const std::string& url, int bytes);

//! The lab bus beside a robot bus: udpm on the same group with the same options at the next port; any other
//! provider (memq://): the same URL, one bus for both.
std::string lab_beside(const std::string& robot_url);
//! The robot bus's camera port: udpm on the same group with the same options two ports up (the lab bus is
//! one up); any other provider: the same URL. Every udpm socket on a port receives every datagram sent to
//! it, so images on a port of their own reach only their readers (perception, a recorder).
std::string cameras_beside(const std::string& robot_url);
//! `url` with its udpm port moved by `offset`; any other provider, or a port out of range: `url` itself.
std::string port_beside(const std::string& url, int offset);
//! The port of a udpm URL, -1 for anything else.
int udpm_port(const std::string& url);

}  // namespace juggler::lcm_url
