// juggler-replay-planner --run RUN_DIR | LOG [planner options]: feeds the planner's inputs of a recorded run
// (IIWA_STATUS, CONTROLLER_STATUS, BALL_STATE), in log order, to a fresh
// planner node on memq:// and collects the PLANs it publishes. It runs the planner with the options the run
// gave it (--run reads them from the run's commands.json, and the log beside it) and prints how many plans it
// made and a digest of their bytes; --compare checks them, byte for byte, against the PLANs in the log;
// --plans-out writes one line per plan (id, utime, bytes, digest) for a diff between two builds of the
// planner. Exit 0, 1 when --compare finds a difference, 2 on a bad log or options, 3 on a log with no
// readable event.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "daemon/planner/planner_options.hpp"
#include "tools/lcmtypes/log_reader.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;

std::uint64_t fnv1a(const Bytes& b, std::uint64_t h = 1469598103934665603ULL) {
  for (const auto c : b) h = (h ^ c) * 1099511628211ULL;
  return h;
}

struct Collector {
  std::vector<Bytes> plans;
  void on_plan(const lcm::ReceiveBuffer* rb, const std::string&) {
    const auto* p = static_cast<const std::uint8_t*>(rb->data);
    plans.emplace_back(p, p + rb->data_size);
  }
};

// plan_t: utime, plan_id (big-endian int64 after the 8-byte fingerprint)
std::int64_t be64_at(const Bytes& b, std::size_t at) {
  if (b.size() < at + 8) return -1;
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v = (v << 8) | b[at + i];
  return static_cast<std::int64_t>(v);
}

// The planner's options from a run folder's commands.json (the arguments after juggler-planner, which may
// itself follow a wrapper such as `ip netns exec`); throws naming what is missing.
void planner_flags_of_run(const std::string& dir, juggler::planner::PlannerFlags* flags) {
  std::ifstream in(dir + "/commands.json");
  if (!in)
    throw std::runtime_error(dir + "/commands.json: cannot read (a run folder of juggler-run holds one)");
  const auto cmds = nlohmann::json::parse(in);
  if (!cmds.contains("planner") || !cmds["planner"].is_array())
    throw std::runtime_error(dir + "/commands.json: no planner process in this run");
  const auto argv = cmds["planner"].get<std::vector<std::string>>();
  std::size_t at = 0;
  while (at < argv.size() && std::filesystem::path(argv[at]).filename() != "juggler-planner") ++at;
  if (at == argv.size())
    throw std::runtime_error(dir + "/commands.json: the planner's command runs no juggler-planner");
  std::vector<std::string> args(argv.rbegin(), argv.rend() - static_cast<long>(at) - 1);  // CLI11: reversed
  CLI::App app;
  juggler::planner::add_planner_options(app, flags);
  app.parse(args);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-replay-planner: a recorded run's planner inputs through a fresh planner; its PLANs"};
  std::string log_path, plans_out;
  bool compare = false, verbose = false;
  juggler::planner::PlannerFlags flags;
  std::string run_dir;
  app.add_option("LOG", log_path, "lcm-logger log of the run (give the planner's options too)");
  app.add_option("--run", run_dir,
                 "a juggler-run folder: its run.lcmlog, with the planner's options of commands.json");
  app.add_option("--plans-out", plans_out, "write one line per replayed plan: id utime bytes digest");
  app.add_flag("--compare", compare, "compare the replayed PLANs with the logged ones, byte for byte");
  app.add_flag("--verbose", verbose, "keep the planner's own log lines");
  juggler::planner::add_planner_options(app, &flags);
  CLI11_PARSE(app, argc, argv);

  spdlog::set_level(verbose ? spdlog::level::info : spdlog::level::err);
  std::vector<Bytes> logged;
  Collector out;
  long fed = 0;
  try {
    if (!run_dir.empty()) {
      planner_flags_of_run(run_dir, &flags);
      if (log_path.empty()) log_path = run_dir + "/run.lcmlog";
    }
    if (log_path.empty()) throw std::invalid_argument("give a LOG or --run RUN_DIR");
    auto setup = juggler::planner::resolve_planner_setup(flags);
    setup.opt.duration_s = 0;
    setup.opt.lockstep_lcm_url.clear();  // acknowledgements stay on memq:// with everything else
    lcm::LCM lcm("memq://");
    if (!lcm.good()) throw std::runtime_error("memq:// LCM not available");
    juggler::planner::NodeOnBus node(lcm, setup.robot, setup.cfg, setup.pc, setup.opt);
    lcm.subscribe("PLAN", &Collector::on_plan, &out);
    std::printf("planner subscribes:");
    for (const auto& c : node.channels()) std::printf(" %s", c.c_str());
    std::printf("\n");
    const std::set<std::string> inputs{"IIWA_STATUS", "CONTROLLER_STATUS", "BALL_STATE"};
    juggler::lcmtypes::LogReader log(log_path);
    while (const lcm::LogEvent* e = log.next()) {
      const auto* d = static_cast<const std::uint8_t*>(e->data);
      if (e->channel == "PLAN") logged.emplace_back(d, d + e->datalen);
      if (!inputs.count(e->channel)) continue;
      ++fed;
      lcm.publish(e->channel, e->data, static_cast<unsigned>(e->datalen));
      while (lcm.handleTimeout(0) > 0) {
      }
    }
    if (log.damaged()) std::fprintf(stderr, "juggler-replay-planner: %s\n", log.damage_description().c_str());
  } catch (const juggler::lcmtypes::LogUnreadable& e) {
    std::fprintf(stderr, "juggler-replay-planner: damaged: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-replay-planner: %s\n", e.what());
    return 2;
  }
  std::uint64_t digest = 1469598103934665603ULL;
  for (const auto& p : out.plans) digest = fnv1a(p, digest);
  std::printf("inputs fed %ld; plans replayed %zu, logged %zu; digest %016llx\n", fed, out.plans.size(),
              logged.size(), static_cast<unsigned long long>(digest));
  if (!plans_out.empty()) {
    std::ofstream f(plans_out);
    for (const auto& p : out.plans)
      f << be64_at(p, 16) << ' ' << be64_at(p, 8) << ' ' << p.size() << ' ' << std::hex << fnv1a(p)
        << std::dec << '\n';
    if (!f) {
      std::fprintf(stderr, "juggler-replay-planner: cannot write %s\n", plans_out.c_str());
      return 2;
    }
  }
  if (!compare) return 0;
  std::size_t same = 0;
  const std::size_t n = std::min(out.plans.size(), logged.size());
  std::size_t first_diff = n;
  for (std::size_t i = 0; i < n; ++i) {
    if (out.plans[i] == logged[i])
      ++same;
    else if (first_diff == n)
      first_diff = i;
  }
  std::printf("identical %zu of %zu logged plans\n", same, logged.size());
  if (first_diff < n)
    std::printf("first difference: plan %lld (logged utime %lld, replayed utime %lld)\n",
                static_cast<long long>(be64_at(logged[first_diff], 16)),
                static_cast<long long>(be64_at(logged[first_diff], 8)),
                static_cast<long long>(be64_at(out.plans[first_diff], 8)));
  return same == logged.size() && out.plans.size() == logged.size() ? 0 : 1;
}
