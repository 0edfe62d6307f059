#include "daemon/common/subprocess.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <thread>

extern char** environ;

namespace juggler::proc {

std::string self_dir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  const std::string p(buf, static_cast<std::size_t>(n));
  return p.substr(0, p.find_last_of('/'));
}

std::vector<char*> c_argv(const std::vector<std::string>& argv) {
  std::vector<char*> a;
  a.reserve(argv.size() + 1);
  for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
  a.push_back(nullptr);
  return a;
}

namespace {

int decode_status(int st) {
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return 127;
}

int wait_status(pid_t pid) {
  int st = 0;
  while (waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) return 127;
  return decode_status(st);
}

// In the child between fork and exec: async-signal-safe calls only.
void redirect_in_child(int fd, const Redirect& r) {
  if (r.path.empty()) return;
  const int f = open(r.path.c_str(), O_WRONLY | O_CREAT | (r.append ? O_APPEND : O_TRUNC), 0644);
  if (f >= 0 && f != fd) {
    dup2(f, fd);
    close(f);
  }
}

void add_redirect(posix_spawn_file_actions_t* fa, int fd, const Redirect& r) {
  if (r.path.empty()) return;
  posix_spawn_file_actions_addopen(fa, fd, r.path.c_str(),
                                   O_WRONLY | O_CREAT | (r.append ? O_APPEND : O_TRUNC), 0644);
}

}  // namespace

int run(const std::vector<std::string>& argv, const Redirect& out, const Redirect& err, bool err_to_out) {
  if (argv.empty()) return 127;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  add_redirect(&fa, STDOUT_FILENO, out);
  if (err_to_out) {
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  } else {
    add_redirect(&fa, STDERR_FILENO, err);
  }
  auto a = c_argv(argv);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, a[0], &fa, nullptr, a.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return 127;
  return wait_status(pid);
}

std::string capture(const std::vector<std::string>& argv, int* status, bool with_stderr) {
  std::string out;
  *status = 127;
  if (argv.empty()) return out;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return out;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
  if (with_stderr) {
    posix_spawn_file_actions_adddup2(&fa, fds[1], STDERR_FILENO);
  } else {
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  }
  auto a = c_argv(argv);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, a[0], &fa, nullptr, a.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    return out;
  }
  char buf[4096];
  for (;;) {
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n > 0) {
      out.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  close(fds[0]);
  *status = wait_status(pid);
  return out;
}

int start(const std::vector<std::string>& argv, const StartOptions& o) {
  if (argv.empty()) return -1;
  auto a = c_argv(argv);  // before fork: the child must not allocate
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid != 0) return pid;
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) _exit(127);  // the parent died before the line above
  if (o.fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = o.fifo_priority;
    sched_setscheduler(0, SCHED_FIFO, &sp);
  }
  redirect_in_child(STDOUT_FILENO, o.out);
  if (o.err_to_out) {
    dup2(STDOUT_FILENO, STDERR_FILENO);
  } else {
    redirect_in_child(STDERR_FILENO, o.err);
  }
  execv(a[0], a.data());
  _exit(127);
}

int poll(int pid) {
  int st = 0;
  const pid_t r = waitpid(pid, &st, WNOHANG);
  if (r == pid) return decode_status(st);
  return r == 0 ? -1 : 127;
}

int stop(int pid, double grace_s) {
  if (pid <= 0) return 127;
  kill(pid, SIGTERM);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  while (std::chrono::steady_clock::now() < give_up) {
    const int st = poll(pid);
    if (st >= 0) return st;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  return wait_status(pid);
}

}  // namespace juggler::proc
