// Child processes started from an argv, never through a shell: no text a user wrote (a scenario name, an
// output folder) is ever parsed as a command.
#pragma once

#include <string>
#include <vector>

namespace juggler::proc {

//! Where a child's stdout or stderr goes.
struct Redirect {
  std::string path;     //!< "" inherits the parent's; otherwise a file, created or truncated
  bool append = false;  //!< append to `path` instead of truncating it
};

//! `argv` as execv() and execvp() take it: pointers to its strings (valid while they are), then a nullptr.
std::vector<char*> c_argv(const std::vector<std::string>& argv);

//! The folder of the running executable (where the other juggler binaries are); "." if unknown.
std::string self_dir();

//! Runs `argv` (argv[0] looked up on PATH when it has no '/') and waits for it. Returns its exit status, 128
//! + the signal that killed it, or 127 when it could not be started. `err_to_out` sends stderr where stdout
//! goes.
int run(const std::vector<std::string>& argv, const Redirect& out = {}, const Redirect& err = {},
        bool err_to_out = false);

//! Runs `argv` and returns what it wrote on stdout (stderr discarded unless `with_stderr`); `*status` gets
//! what run() would return.
std::string capture(const std::vector<std::string>& argv, int* status, bool with_stderr = false);

//! How start() runs a child.
struct StartOptions {
  Redirect out, err;
  bool err_to_out = false;
  int fifo_priority = 0;  //!< > 0: SCHED_FIFO at this priority, if permitted (else the default policy)
};

//! Starts `argv` (argv[0] a path) without waiting for it; the child gets SIGTERM if this process dies first,
//! so it never outlives it. Returns its pid, -1 if it could not be forked (an exec failure exits it with
//! 127).
int start(const std::vector<std::string>& argv, const StartOptions& options = {});

//! The exit status of a child start()ed (as run() gives it) once it has ended, -1 while it runs.
int poll(int pid);

//! Stops a child start()ed: SIGTERM, then SIGKILL after `grace_s`; returns its status as run() gives it.
int stop(int pid, double grace_s = 2.0);

}  // namespace juggler::proc
