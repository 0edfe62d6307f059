// Starting and stopping real processes (juggler-sim, juggler-controller) from integration tests.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace juggler::test {

//! Directory of the running test binary (= build/bin, where the processes are).
inline std::string bin_dir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  std::string p(buf, n > 0 ? n : 0);
  return p.substr(0, p.rfind('/'));
}

//! A child process, killed (SIGTERM, then SIGKILL) when it goes out of scope.
class Process {
 public:
  Process(const std::string& exe, const std::vector<std::string>& args, const std::string& log_file) {
    pid_ = fork();
    if (pid_ == 0) {
      if (!log_file.empty()) {
        FILE* f = std::freopen(log_file.c_str(), "w", stdout);
        (void)f;
        dup2(fileno(stdout), fileno(stderr));
      }
      std::vector<char*> argv;
      std::string path = bin_dir() + "/" + exe;
      argv.push_back(const_cast<char*>(path.c_str()));
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(path.c_str(), argv.data());
      _exit(127);
    }
  }
  ~Process() { stop(); }
  //! SIGKILL, no clean-up in the child (as kill -9).
  void kill9() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 100; ++i) {
      if (waitpid(pid_, nullptr, WNOHANG) == pid_) {
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    kill9();
  }
  bool running() const { return pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == 0; }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
};

}  // namespace juggler::test
