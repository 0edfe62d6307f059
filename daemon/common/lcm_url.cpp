#include "lcm_url.hpp"

#include <cstdlib>

namespace juggler::lcm_url {

std::string on_port(int port) { return "udpm://" + std::string(kGroup) + ":" + std::to_string(port) + "?ttl=0"; }

std::string default_url() {
  const char* env = std::getenv("LCM_DEFAULT_URL");
  return env && *env ? std::string(env) : on_port(kDefaultPort);
}

std::string with_receive_buffer(const std::string& url, int bytes) {
  std::string u = url.empty() ? default_url() : url;
  if (u.rfind("udpm://", 0) != 0 || u.find("recv_buf_size") != std::string::npos) return u;
  return u + (u.find('?') == std::string::npos ? "?" : "&") + "recv_buf_size=" + std::to_string(bytes);
}

}  // namespace juggler::lcm_url
