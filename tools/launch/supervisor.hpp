// A small process supervisor: starts the processes of a scenario, prefixes their output, restarts them by
// policy, injects process faults (kill and restart, or start an injector) on a wall or simulated-time
// schedule, samples every child's resident memory and stops everything cleanly.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <functional>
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
  bool ends_run = false;     //!< its clean exit (status 0) ends the run successfully
  double start_delay_s = 0;  //!< [s] wall time after the previous process started
  bool deferred = false;     //!< not started at launch, only by a FaultSpec::Action::kStart
};

//! A fault of a scenario. Kinds that act at launch (process arguments such as the simulator's drop fraction)
//! have Action::kNone: the supervisor only reports them; the others fire once at `at_s` of wall time after
//! launch or, when `at_sim_s` >= 0, once the simulated clock reaches it.
struct FaultSpec {
  enum class Action { kNone, kSignal, kStart, kPause };
  std::string kind;  //!< e.g. "kill", "restart", "malformed", "packet_drops" (what summary.json reports)
  std::map<std::string, std::string> params;  //!< the scenario's parameters, as written (for the report)
  Action action = Action::kSignal;
  double at_s = 0;       //!< [s] wall time after launch
  double at_sim_s = -1;  //!< [s] simulated time (needs a clock, see Supervisor); < 0: use at_s
  std::string process;   //!< kSignal: the victim; kStart: the deferred process to start
  int signal = 9;        //!< kSignal: e.g. SIGKILL
  bool restart = true;   //!< kSignal: start it again right away (a planned restart); false: it stays down
  double pause_s = 0;    //!< kPause: [s] wall time between SIGSTOP and SIGCONT (a stalled process)
};

//! One fault as it happened.
struct FaultRecord {
  std::size_t index = 0;  //!< into the FaultSpec list
  bool fired = false;     //!< false: its time never came (or the process was not running)
  double t_wall_s = -1;   //!< [s] after launch
  int64_t epoch_us = 0;   //!< wall clock (gettimeofday, the clock of lcm-logger's timestamps)
  double sim_s = -1;      //!< [s] the simulated clock when it fired (-1 unknown)
  pid_t pid = -1;         //!< victim (kSignal) or started process (kStart)
  std::string text;       //!< human-readable
};

//! One exit of a child process.
struct ExitRecord {
  std::string process;
  pid_t pid = -1;
  double t_wall_s = 0;  //!< [s] after launch
  int64_t epoch_us = 0;
  std::string status;      //!< "exited with status 0", "killed by signal 9 (Killed)"
  bool clean = false;      //!< exited with status 0
  bool by_fault = false;   //!< a FaultSpec signal caused it
  bool at_stop = false;    //!< stopped by the supervisor at the end of the run
  bool restarted = false;  //!< started again (planned or by policy)
};

//! Resident memory of one process instance (a restart is a new instance), sampled from /proc/PID/status.
struct MemorySeries {
  std::string process;
  int instance = 1;  //!< 1 for the first start, 2 after the first restart, ...
  pid_t pid = -1;
  std::vector<double> t_s;     //!< [s] wall time after launch of each sample
  std::vector<double> rss_mb;  //!< [MB] VmRSS (1 MB = 2^20 bytes)
};

//! What a run ended with.
struct Outcome {
  int exit_code = 0;                         //!< 0 success; 1 a process failed; 130 interrupted
  std::string failed_process;                //!< the process that failed, when exit_code == 1
  std::string reason;                        //!< e.g. "exited with status 3", "killed by signal 11"
  std::map<std::string, int> restarts;       //!< unplanned restarts per process
  std::vector<std::string> faults_injected;  //!< human-readable record of each injected fault
  std::vector<FaultRecord> faults;           //!< one per FaultSpec, in order
  std::vector<ExitRecord> exits;             //!< every child exit, in order
  std::vector<std::string> alive_at_end;  //!< processes running when the run ended (+ the one that ended it)
  std::vector<MemorySeries> memory;       //!< one per process instance
};

//! Runs the processes until one that ends the run exits, one fails beyond its policy, or SIGINT/SIGTERM.
class Supervisor {
 public:
  //! `sim_clock` returns the simulated time in seconds (< 0 while unknown); needed by faults with at_sim_s.
  Supervisor(std::vector<ProcessSpec> processes, std::vector<FaultSpec> faults, std::string bin_dir,
             std::function<double()> sim_clock = {});
  //! max_wall_s 0: no limit. memory_period_s: wall seconds between memory samples (0: none).
  Outcome run(double max_wall_s = 0, double memory_period_s = 1.0);

 private:
  struct Child {
    ProcessSpec spec;
    pid_t pid = -1;
    int out_fd = -1;
    std::string partial;  //!< output line not yet complete
    int restarts = 0;
    int instances = 0;
    bool planned_restart = false;
    bool fault_kill = false;  //!< killed by a fault that does not restart it: its exit is expected
    std::size_t memory = 0;   //!< index of its current MemorySeries in the outcome
  };
  void start(Child& c);
  void drain(Child& c, bool all);
  void stop_all();
  void sample_memory();
  void record_exit(Child& c, int status, bool by_fault, bool at_stop);
  double elapsed() const;
  std::vector<Child> children_;
  std::vector<FaultSpec> faults_;
  std::string bin_dir_;
  std::function<double()> sim_clock_;
  double t0_ = 0;
  Outcome out_;
};

//! Folder of the running executable (build/bin), where the other juggler-* executables live.
std::string self_dir();

//! "never" | "on-failure" | "always"; throws std::invalid_argument otherwise.
Restart parse_restart(const std::string& s);

//! VmRSS of a process in kB from /proc/PID/status; -1 when it cannot be read.
long read_vmrss_kb(pid_t pid);

}  // namespace juggler::launch
