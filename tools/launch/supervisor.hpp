// A small process supervisor: starts the processes of a scenario, prefixes their output, restarts them by
// policy, injects process faults (kill and restart) and stops everything cleanly.
#pragma once

#include <sys/types.h>

#include <map>
#include <string>
#include <vector>

namespace juggler::launch {

//! When a process that exits is started again.
enum class Restart { kNever, kOnFailure, kAlways };

//! One process of a scenario.
struct ProcessSpec {
  std::string name;               //!< prefix of its output lines, e.g. "sim"
  std::vector<std::string> argv;  //!< argv[0] is resolved against the bin dir when it has no '/'
  Restart restart = Restart::kNever;
  int max_restarts = 3;
  bool ends_run = false;          //!< its clean exit (status 0) ends the run successfully
  double start_delay_s = 0;       //!< [s] wall time after the previous process started
};

//! A process fault injected at a wall time after start.
struct FaultSpec {
  double at_s = 0;            //!< [s] wall time after launch
  std::string process;        //!< name of the victim
  int signal = 9;             //!< e.g. SIGKILL
  bool restart = true;        //!< start it again right away (counts as a planned restart)
};

//! What a run ended with.
struct Outcome {
  int exit_code = 0;              //!< 0 success; 1 a process failed; 130 interrupted
  std::string failed_process;     //!< the process that failed, when exit_code == 1
  std::string reason;             //!< e.g. "exited with status 3", "killed by signal 11"
  std::map<std::string, int> restarts;  //!< unplanned restarts per process
  std::vector<std::string> faults_injected;  //!< human-readable record of each injected fault
};

//! Runs the processes until one that ends the run exits, one fails beyond its policy, or SIGINT/SIGTERM.
class Supervisor {
 public:
  Supervisor(std::vector<ProcessSpec> processes, std::vector<FaultSpec> faults, std::string bin_dir);
  Outcome run(double max_wall_s = 0);  //!< max_wall_s 0: no limit

 private:
  struct Child {
    ProcessSpec spec;
    pid_t pid = -1;
    int out_fd = -1;
    std::string partial;  //!< output line not yet complete
    int restarts = 0;
    bool planned_restart = false;
  };
  void start(Child& c);
  void drain(Child& c, bool all);
  void stop_all();
  std::vector<Child> children_;
  std::vector<FaultSpec> faults_;
  std::string bin_dir_;
};

//! Folder of the running executable (build/bin), where the other juggler-* executables live.
std::string self_dir();

//! "never" | "on-failure" | "always"; throws std::invalid_argument otherwise.
Restart parse_restart(const std::string& s);

}  // namespace juggler::launch
