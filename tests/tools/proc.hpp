// Test helpers: start real processes (own process group), wait with a timeout, read their output files.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/common/subprocess.hpp"

namespace testproc {

//! A started child process.
struct Proc {
  pid_t pid = -1;
  bool done = false;
  int code = -1;  //!< exit code, or 128 + signal
};

//! Starts `args` with stdout/stderr redirected to files ("" keeps the test's); own process group.
inline Proc spawn(const std::vector<std::string>& args, const std::string& out = "",
                  const std::string& err = "") {
  Proc p;
  p.pid = fork();
  if (p.pid == 0) {
    setpgid(0, 0);
    if (!out.empty()) {
      const int fd = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
    }
    if (!err.empty()) {
      const int fd = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 2);
    }
    std::vector<char*> a = juggler::proc::c_argv(args);
    execvp(a[0], a.data());
    _exit(127);
  }
  return p;
}

//! Waits up to `timeout_s`; on timeout kills the process group and returns false.
inline bool wait_for(Proc& p, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!p.done) {
    int status = 0;
    if (waitpid(p.pid, &status, WNOHANG) == p.pid) {
      p.done = true;
      p.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return true;
    }
    if (std::chrono::steady_clock::now() > end) {
      kill(-p.pid, SIGKILL);
      waitpid(p.pid, &status, 0);
      p.done = true;
      p.code = 128 + SIGKILL;
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

//! Sends `sig` to the process group of `p`.
inline void signal_group(const Proc& p, int sig) {
  if (!p.done) kill(-p.pid, sig);
}

//! Runs to completion (timeout_s) and returns the exit code; output to the given files.
inline int run(const std::vector<std::string>& args, double timeout_s, const std::string& out = "",
               const std::string& err = "") {
  Proc p = spawn(args, out, err);
  wait_for(p, timeout_s);
  return p.code;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

//! A udpm URL on a port of its own, so concurrent test runs on one host do not hear each other.
inline std::string private_lcm_url(int salt) {
  const int port = 7700 + static_cast<int>((getpid() * 7 + salt) % 250);
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

}  // namespace testproc
