#include "supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace juggler::launch {
namespace {

volatile sig_atomic_t g_interrupted = 0;
void on_signal(int) { g_interrupted = 1; }

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
                                  strsignal(WTERMSIG(status)) + ")";
  return "stopped";
}

}  // namespace

std::string self_dir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string p(buf, n);
  return p.substr(0, p.find_last_of('/'));
}

Restart parse_restart(const std::string& s) {
  if (s == "never") return Restart::kNever;
  if (s == "on-failure") return Restart::kOnFailure;
  if (s == "always") return Restart::kAlways;
  throw std::invalid_argument("restart policy '" + s + "' is not one of never, on-failure, always");
}

Supervisor::Supervisor(std::vector<ProcessSpec> processes, std::vector<FaultSpec> faults, std::string bin_dir)
    : faults_(std::move(faults)), bin_dir_(std::move(bin_dir)) {
  for (auto& p : processes) {
    Child c;
    c.spec = std::move(p);
    children_.push_back(std::move(c));
  }
}

void Supervisor::start(Child& c) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  std::vector<std::string> args = c.spec.argv;
  if (args.empty()) throw std::invalid_argument("process '" + c.spec.name + "' has an empty command");
  if (args[0].find('/') == std::string::npos && !bin_dir_.empty() && access((bin_dir_ + "/" + args[0]).c_str(), X_OK) == 0)
    args[0] = bin_dir_ + "/" + args[0];
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    setpgid(0, 0);
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> cargs;
    for (auto& a : args) cargs.push_back(a.data());
    cargs.push_back(nullptr);
    execvp(cargs[0], cargs.data());
    std::fprintf(stderr, "cannot start %s: %s\n", cargs[0], std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  c.pid = pid;
  c.out_fd = fds[0];
  std::fprintf(stdout, "[launch] started %s (pid %d): %s\n", c.spec.name.c_str(), pid, args[0].c_str());
  std::fflush(stdout);
}

void Supervisor::drain(Child& c, bool all) {
  if (c.out_fd < 0) return;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(c.out_fd, buf, sizeof buf);
    if (n <= 0) {
      if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
        close(c.out_fd);
        c.out_fd = -1;
      }
      break;
    }
    c.partial.append(buf, n);
    std::size_t pos;
    while ((pos = c.partial.find('\n')) != std::string::npos) {
      std::fprintf(stdout, "[%s] %s\n", c.spec.name.c_str(), c.partial.substr(0, pos).c_str());
      c.partial.erase(0, pos + 1);
    }
    if (!all) break;
  }
  if (c.out_fd < 0 && !c.partial.empty()) {
    std::fprintf(stdout, "[%s] %s\n", c.spec.name.c_str(), c.partial.c_str());
    c.partial.clear();
  }
  std::fflush(stdout);
}

void Supervisor::stop_all() {
  for (auto& c : children_)
    if (c.pid > 0) kill(-c.pid, SIGINT);
  const double deadline = now_s() + 3.0;
  for (;;) {
    bool alive = false;
    for (auto& c : children_) {
      if (c.pid <= 0) continue;
      drain(c, true);
      int status = 0;
      if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
        c.pid = -1;
      } else {
        alive = true;
      }
    }
    if (!alive) break;
    if (now_s() > deadline) {
      for (auto& c : children_)
        if (c.pid > 0) {
          std::fprintf(stdout, "[launch] %s did not stop on SIGINT; SIGKILL\n", c.spec.name.c_str());
          kill(-c.pid, SIGKILL);
          waitpid(c.pid, nullptr, 0);
          c.pid = -1;
        }
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& c : children_) drain(c, true);
}

Outcome Supervisor::run(double max_wall_s) {
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  Outcome out;
  const double t0 = now_s();
  for (auto& c : children_) {
    if (c.spec.start_delay_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(c.spec.start_delay_s));
    start(c);
  }
  std::vector<bool> fault_done(faults_.size(), false);
  while (!g_interrupted) {
    std::vector<pollfd> pfds;
    for (auto& c : children_)
      if (c.out_fd >= 0) pfds.push_back({c.out_fd, POLLIN, 0});
    poll(pfds.data(), pfds.size(), 20);
    for (auto& c : children_) drain(c, false);
    const double t = now_s() - t0;
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      if (fault_done[i] || t < faults_[i].at_s) continue;
      fault_done[i] = true;
      for (auto& c : children_) {
        if (c.spec.name != faults_[i].process || c.pid <= 0) continue;
        c.planned_restart = faults_[i].restart;
        kill(-c.pid, faults_[i].signal);
        out.faults_injected.push_back("t=" + std::to_string(t) + " s: signal " + std::to_string(faults_[i].signal) +
                                      " to " + c.spec.name + (faults_[i].restart ? ", restarted" : ""));
        std::fprintf(stdout, "[launch] fault: %s\n", out.faults_injected.back().c_str());
      }
    }
    for (auto& c : children_) {
      if (c.pid <= 0) continue;
      int status = 0;
      if (waitpid(c.pid, &status, WNOHANG) != c.pid) continue;
      drain(c, true);
      c.pid = -1;
      const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      const std::string why = describe_status(status);
      std::fprintf(stdout, "[launch] %s %s\n", c.spec.name.c_str(), why.c_str());
      if (c.planned_restart) {
        c.planned_restart = false;
        start(c);
        continue;
      }
      if (clean && c.spec.ends_run) {
        stop_all();
        out.restarts.clear();
        for (auto& k : children_) out.restarts[k.spec.name] = k.restarts;
        return out;
      }
      const bool again = c.spec.restart == Restart::kAlways || (c.spec.restart == Restart::kOnFailure && !clean);
      if (again && c.restarts < c.spec.max_restarts) {
        ++c.restarts;
        std::fprintf(stdout, "[launch] restarting %s (%d of %d)\n", c.spec.name.c_str(), c.restarts,
                     c.spec.max_restarts);
        start(c);
        continue;
      }
      if (clean && c.spec.restart == Restart::kNever && !c.spec.ends_run) continue;  // done, others go on
      out.exit_code = 1;
      out.failed_process = c.spec.name;
      out.reason = why;
      stop_all();
      for (auto& k : children_) out.restarts[k.spec.name] = k.restarts;
      return out;
    }
    if (max_wall_s > 0 && now_s() - t0 > max_wall_s) {
      out.exit_code = 1;
      out.failed_process = "launch";
      out.reason = "wall-clock limit of " + std::to_string(max_wall_s) + " s reached";
      break;
    }
  }
  if (g_interrupted) {
    out.exit_code = 130;
    out.reason = "interrupted";
  }
  stop_all();
  for (auto& k : children_) out.restarts[k.spec.name] = k.restarts;
  return out;
}

}  // namespace juggler::launch
