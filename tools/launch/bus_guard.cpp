#include "tools/launch/bus_guard.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <lcm/lcm-cpp.hpp>
#include <stdexcept>

#include "daemon/common/lcm_url.hpp"

namespace juggler::launch {

bool udp_port_free(int port) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  close(fd);
  return ok;
}

std::string private_lcm_url(unsigned salt) {
  constexpr int kFirst = 20000, kCount = 12000;
  const unsigned start = (salt * 2654435761u) % kCount;
  for (int i = 0; i < kCount; ++i) {
    const int port = kFirst + static_cast<int>((start + 7919u * static_cast<unsigned>(i)) % kCount);
    if (udp_port_free(port) && udp_port_free(port + 1) && udp_port_free(port + 2))
      return lcm_url::on_port(port);  // the lab bus: port + 1, the cameras: port + 2
  }
  throw std::runtime_error(
      "no three free UDP ports side by side in 20000-32001 for a private robot bus, lab bus and camera port");
}

std::string choose_lcm_url(const std::string& explicit_url) {
  std::string url = explicit_url;
  if (url.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    if (env && *env) url = env;
  }
  if (url.empty()) {
    const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
    url = private_lcm_url(static_cast<unsigned>(getpid()) ^ static_cast<unsigned>(now));
  }
  setenv("LCM_DEFAULT_URL", url.c_str(), 1);
  return url;
}

namespace {

// `explicit_url`, else $variable, else `beside`; the variable is set to the choice for the children.
std::string choose_url(const std::string& explicit_url, const char* variable, const std::string& beside) {
  std::string url = explicit_url;
  if (url.empty()) {
    const char* env = std::getenv(variable);
    if (env && *env) url = env;
  }
  if (url.empty()) url = beside;
  setenv(variable, url.c_str(), 1);
  return url;
}

std::string from_environment(const char* variable, const std::string& beside) {
  const char* env = std::getenv(variable);
  return env && *env ? std::string(env) : beside;
}

}  // namespace

std::string choose_lab_url(const std::string& explicit_url, const std::string& robot_url) {
  return choose_url(explicit_url, kLabUrlVariable, lcm_url::lab_beside(robot_url));
}

std::string lab_url_from_environment(const std::string& robot_url) {
  return from_environment(kLabUrlVariable, lcm_url::lab_beside(robot_url));
}

std::string choose_camera_url(const std::string& explicit_url, const std::string& robot_url) {
  return choose_url(explicit_url, kCameraUrlVariable, lcm_url::cameras_beside(robot_url));
}

std::string camera_url_from_environment(const std::string& robot_url) {
  return from_environment(kCameraUrlVariable, lcm_url::cameras_beside(robot_url));
}

bool is_lab_channel(const std::string& channel) {
  for (const char* c :
       {"SIM_STATUS", "SIM_EVENT", "SIM_CONTROL", "BALL_TRUTH", "IIWA_FRI_STATE", "LOCKSTEP_ACK"})
    if (channel == c) return true;
  return false;
}

std::map<std::string, long> bus_traffic(const std::string& url, double listen_s) {
  lcm::LCM lcm(url);
  if (!lcm.good()) throw std::runtime_error("cannot open LCM URL " + url);
  std::map<std::string, long> seen;
  struct Counter {
    std::map<std::string, long>* seen;
    void on(const lcm::ReceiveBuffer*, const std::string& channel) { ++(*seen)[channel]; }
  } counter{&seen};
  lcm.subscribe(".*", &Counter::on, &counter);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(listen_s);
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    lcm.handleTimeout(static_cast<int>(left.count()));
  }
  return seen;
}

void require_quiet_bus(const std::string& url, double listen_s) {
  const auto seen = bus_traffic(url, listen_s);
  if (seen.empty()) return;
  std::string list;
  long total = 0;
  for (const auto& [ch, n] : seen) {
    if (!list.empty()) list += ", ";
    list += ch + " x" + std::to_string(n);
    total += n;
  }
  throw std::runtime_error(
      "the bus " + url + " is in use (" + std::to_string(total) + " messages in " +
      std::to_string(listen_s).substr(0, 4) + " s: " + list +
      "): another run, or the processes of one, is on it. Stop it, or leave --lcm-url out "
      "so that this run takes a private port");
}

void require_quiet_buses(const std::vector<std::string>& urls, double listen_s) {
  for (std::size_t i = 0; i < urls.size(); ++i)
    if (std::find(urls.begin(), urls.begin() + static_cast<std::ptrdiff_t>(i), urls[i]) ==
        urls.begin() + static_cast<std::ptrdiff_t>(i))
      require_quiet_bus(urls[i], listen_s);
}

}  // namespace juggler::launch
