#include "tools/launch/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "daemon/common/subprocess.hpp"

namespace juggler::launch {
namespace {

volatile sig_atomic_t g_interrupted = 0;
void on_signal(int) { g_interrupted = 1; }

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

int64_t epoch_us() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  return "stopped";
}

}  // namespace

std::string self_dir() { return proc::self_dir(); }

Restart parse_restart(const std::string& s) {
  if (s == "never") return Restart::kNever;
  if (s == "on-failure") return Restart::kOnFailure;
  if (s == "always") return Restart::kAlways;
  throw std::invalid_argument("restart policy '" + s + "' is not one of never, on-failure, always");
}

Supervisor::Supervisor(std::vector<ProcessSpec> processes, std::vector<FaultSpec> faults, std::string bin_dir,
                       std::function<double()> sim_clock)
    : faults_(std::move(faults)), bin_dir_(std::move(bin_dir)), sim_clock_(std::move(sim_clock)) {
  for (auto& p : processes) {
    Child c;
    c.spec = std::move(p);
    children_.push_back(std::move(c));
  }
}

double Supervisor::elapsed() const { return now_s() - t0_; }

void Supervisor::start(Child& c) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  std::vector<std::string> args = c.spec.argv;
  if (args.empty()) throw std::invalid_argument("process '" + c.spec.name + "' has an empty command");
  if (args[0].find('/') == std::string::npos && !bin_dir_.empty() &&
      access((bin_dir_ + "/" + args[0]).c_str(), X_OK) == 0)
    args[0] = bin_dir_ + "/" + args[0];
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    setpgid(0, 0);
    // A child dies with its supervisor (kill -KILL, a closed terminal): no orphan keeps the bus or the log.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);  // the supervisor died before the line above
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> cargs = proc::c_argv(args);
    execvp(cargs[0], cargs.data());
    std::fprintf(stderr, "cannot start %s: %s\n", cargs[0], std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  c.pid = pid;
  c.out_fd = fds[0];
  MemorySeries m;
  m.process = c.spec.name;
  m.instance = ++c.instances;
  m.pid = pid;
  c.memory = out_.memory.size();
  out_.memory.push_back(std::move(m));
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

void Supervisor::record_exit(Child& c, int status, bool by_fault, bool at_stop) {
  ExitRecord e;
  e.process = c.spec.name;
  e.pid = c.pid;
  e.t_wall_s = elapsed();
  e.epoch_us = epoch_us();
  e.status = describe_status(status);
  e.clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  e.by_fault = by_fault;
  e.at_stop = at_stop;
  out_.exits.push_back(e);
  c.pid = -1;
}

void Supervisor::sample_memory() {
  const double t = elapsed();
  for (auto& c : children_) {
    if (c.pid <= 0) continue;
    const long kb = read_vmrss_kb(c.pid);
    if (kb < 0) continue;  // exited, not yet reaped
    auto& m = out_.memory[c.memory];
    m.t_s.push_back(t);
    m.rss_mb.push_back(kb / 1024.0);
  }
}

void Supervisor::stop_all() {
  for (auto& c : children_)
    if (c.pid > 0) {
      kill(-c.pid, SIGCONT);  // a paused one could not act on SIGINT
      kill(-c.pid, SIGINT);
    }
  const double deadline = now_s() + 3.0;
  for (;;) {
    bool alive = false;
    for (auto& c : children_) {
      if (c.pid <= 0) continue;
      drain(c, true);
      int status = 0;
      if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
        record_exit(c, status, false, true);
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
          int status = 0;
          waitpid(c.pid, &status, 0);
          record_exit(c, status, false, true);
        }
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& c : children_) drain(c, true);
}

Outcome Supervisor::run(double max_wall_s, double memory_period_s) {
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGHUP, on_signal);  // a closed terminal or SSH session stops the run as Ctrl-C does
  signal(SIGPIPE, SIG_IGN);
  out_ = Outcome{};
  out_.faults.resize(faults_.size());
  for (std::size_t i = 0; i < faults_.size(); ++i) out_.faults[i].index = i;
  t0_ = now_s();
  std::vector<bool> fault_done(faults_.size(), false);
  std::vector<double> resume_at(faults_.size(), -1.0);  //!< [s] wall: SIGCONT due (pause faults)
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].action != FaultSpec::Action::kNone) continue;
    // Acts through the processes' arguments from the start.
    auto& r = out_.faults[i];
    r.fired = true;
    r.t_wall_s = 0;
    r.epoch_us = epoch_us();
    r.sim_s = 0;
    r.text = faults_[i].kind + " from the start";
    fault_done[i] = true;
  }
  auto finish = [&] {
    for (auto& k : children_) out_.restarts[k.spec.name] = k.restarts;
    for (std::size_t i = 0; i < faults_.size(); ++i)
      if (!fault_done[i]) out_.faults[i].text = "never fired: the run ended first";
    return out_;
  };
  for (auto& c : children_) {
    if (c.spec.deferred) continue;
    if (c.spec.start_delay_s > 0)
      std::this_thread::sleep_for(std::chrono::duration<double>(c.spec.start_delay_s));
    start(c);
  }
  double next_sample = memory_period_s;  // the first sample after start-up
  while (!g_interrupted) {
    std::vector<pollfd> pfds;
    for (auto& c : children_)
      if (c.out_fd >= 0) pfds.push_back({c.out_fd, POLLIN, 0});
    poll(pfds.data(), pfds.size(), 20);
    for (auto& c : children_) drain(c, false);
    const double t = elapsed();
    if (memory_period_s > 0 && t >= next_sample) {
      sample_memory();
      next_sample = t + memory_period_s;
    }
    for (std::size_t i = 0; i < faults_.size(); ++i) {  // paused processes due to go on
      if (resume_at[i] < 0 || t < resume_at[i]) continue;
      resume_at[i] = -1;
      for (auto& c : children_)
        if (c.spec.name == faults_[i].process && c.pid > 0 && c.pid == out_.faults[i].pid) {
          kill(-c.pid, SIGCONT);
          char buf[96];
          std::snprintf(buf, sizeof buf, ", continued (SIGCONT) at t=%.2f s wall", t);
          out_.faults[i].text += buf;
          std::fprintf(stdout, "[launch] fault %s: %s continued\n", faults_[i].kind.c_str(),
                       c.spec.name.c_str());
        }
    }
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      if (fault_done[i]) continue;
      const auto& f = faults_[i];
      const double sim = sim_clock_ ? sim_clock_() : -1.0;
      if (f.at_sim_s >= 0 ? sim < f.at_sim_s : t < f.at_s) continue;
      fault_done[i] = true;
      auto& r = out_.faults[i];
      r.t_wall_s = t;
      r.epoch_us = epoch_us();
      r.sim_s = sim;
      for (auto& c : children_) {
        if (c.spec.name != f.process) continue;
        char when[96];
        std::snprintf(when, sizeof when, "t=%.2f s wall, %.3f s simulated: ", t, sim);
        if (f.action == FaultSpec::Action::kSignal && c.pid > 0) {
          c.planned_restart = f.restart;
          c.fault_kill = !f.restart;
          r.pid = c.pid;
          r.fired = kill(-c.pid, f.signal) == 0;
          r.text = when + std::string("signal ") + std::to_string(f.signal) + " to " + c.spec.name +
                   (f.restart ? ", restarted" : ", not restarted");
        } else if (f.action == FaultSpec::Action::kPause && c.pid > 0) {
          r.pid = c.pid;
          r.fired = kill(-c.pid, SIGSTOP) == 0;
          resume_at[i] = t + f.pause_s;
          char buf[64];
          std::snprintf(buf, sizeof buf, "stopped %s (SIGSTOP) for %.2f s", c.spec.name.c_str(), f.pause_s);
          r.text = when + std::string(buf);
        } else if (f.action == FaultSpec::Action::kStart && c.pid <= 0) {
          start(c);
          r.pid = c.pid;
          r.fired = true;
          r.text = when + std::string("started ") + c.spec.name;
        } else {
          r.text = when + c.spec.name + (c.pid > 0 ? " was already running" : " was not running");
        }
      }
      if (r.text.empty()) r.text = "no process named " + f.process;
      out_.faults_injected.push_back(f.kind + ": " + r.text);
      std::fprintf(stdout, "[launch] fault %s: %s\n", f.kind.c_str(), r.text.c_str());
    }
    for (auto& c : children_) {
      if (c.pid <= 0) continue;
      int status = 0;
      if (waitpid(c.pid, &status, WNOHANG) != c.pid) continue;
      drain(c, true);
      const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      const std::string why = describe_status(status);
      const bool by_fault = c.planned_restart || c.fault_kill;
      record_exit(c, status, by_fault, false);
      std::fprintf(stdout, "[launch] %s %s\n", c.spec.name.c_str(), why.c_str());
      if (c.planned_restart) {
        c.planned_restart = false;
        out_.exits.back().restarted = true;
        start(c);
        continue;
      }
      if (c.fault_kill) {  // stays down, as the fault says
        c.fault_kill = false;
        continue;
      }
      if (clean && c.spec.ends_run) {
        for (auto& k : children_)
          if (k.pid > 0 || &k == &c) out_.alive_at_end.push_back(k.spec.name);
        sample_memory();
        stop_all();
        return finish();
      }
      const bool again =
          c.spec.restart == Restart::kAlways || (c.spec.restart == Restart::kOnFailure && !clean);
      if (again && c.restarts < c.spec.max_restarts) {
        ++c.restarts;
        out_.exits.back().restarted = true;
        std::fprintf(stdout, "[launch] restarting %s (%d of %d)\n", c.spec.name.c_str(), c.restarts,
                     c.spec.max_restarts);
        start(c);
        continue;
      }
      if (clean && c.spec.restart == Restart::kNever && !c.spec.ends_run) continue;  // done, others go on
      out_.exit_code = 1;
      out_.failed_process = c.spec.name;
      out_.reason = why;
      for (auto& k : children_)
        if (k.pid > 0) out_.alive_at_end.push_back(k.spec.name);
      stop_all();
      return finish();
    }
    if (max_wall_s > 0 && elapsed() > max_wall_s) {
      out_.exit_code = 1;
      out_.failed_process = "launch";
      out_.reason = "wall-clock limit of " + std::to_string(max_wall_s) + " s reached";
      break;
    }
  }
  if (g_interrupted) {
    out_.exit_code = 130;
    out_.reason = "interrupted";
  }
  for (auto& k : children_)
    if (k.pid > 0) out_.alive_at_end.push_back(k.spec.name);
  sample_memory();
  stop_all();
  return finish();
}

long read_vmrss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  return -1;
}

}  // namespace juggler::launch
