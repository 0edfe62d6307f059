#include "daemon/common/lcm_url.hpp"

#include <cstdlib>

namespace juggler::lcm_url {

std::string on_port(int port) {
  return "udpm://" + std::string(kGroup) + ":" + std::to_string(port) + "?ttl=0";
}

std::string default_url() {
  const char* env = std::getenv("LCM_DEFAULT_URL");
  return env && *env ? std::string(env) : on_port(kDefaultPort);
}

std::string with_receive_buffer(const std::string& url, int bytes) {
  std::string u = url.empty() ? default_url() : url;
  if (u.rfind("udpm://", 0) != 0 || u.find("recv_buf_size") != std::string::npos) return u;
  return u + (u.find('?') == std::string::npos ? "?" : "&") + "recv_buf_size=" + std::to_string(bytes);
}

int udpm_port(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return -1;
  const auto colon = url.find(':', 7);
  if (colon == std::string::npos) return kDefaultPort;  // udpm://GROUP: LCM's default port
  const auto end = url.find_first_not_of("0123456789", colon + 1);
  const std::string digits =
      url.substr(colon + 1, end == std::string::npos ? std::string::npos : end - colon - 1);
  if (digits.empty() || digits.size() > 5) return -1;
  return std::stoi(digits);
}

std::string port_beside(const std::string& url, int offset) {
  std::string u = url.empty() ? default_url() : url;
  const int port = udpm_port(u);
  if (port < 0 || port + offset > 65535 || port + offset < 1) return u;
  const auto colon = u.find(':', 7);
  if (colon == std::string::npos) {
    const auto q = u.find('?');
    const std::string group = u.substr(0, q);
    return group + ":" + std::to_string(port + offset) + (q == std::string::npos ? "" : u.substr(q));
  }
  const auto end = u.find_first_not_of("0123456789", colon + 1);
  return u.substr(0, colon + 1) + std::to_string(port + offset) +
         (end == std::string::npos ? "" : u.substr(end));
}

std::string lab_beside(const std::string& robot_url) { return port_beside(robot_url, 1); }

std::string cameras_beside(const std::string& robot_url) { return port_beside(robot_url, 2); }

}  // namespace juggler::lcm_url
