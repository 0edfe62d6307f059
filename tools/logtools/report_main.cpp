// juggler-report: text (or --json) summary of an LCM log: channels, catches/releases/drops, controller
// timing, status period, errors, and where a damaged log breaks.
#include <CLI/CLI.hpp>
#include <iostream>

#include "tools/lcmtypes/log_reader.hpp"
#include "tools/logtools/log_summary.hpp"
#include "tools/logtools/metadata.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "juggler-report: summary of an LCM log (channels, catches, drops, timing, errors).\n"
      "Exit status: 0 intact log, 3 damaged log (partial report), 1 error."};
  std::string log_path, msgs_dir;
  bool json = false;
  juggler::tools::DumpFilter dump;
  app.add_option("LOG", log_path, "lcm-logger file")->required();
  app.add_flag("--json", json, "print one JSON object");
  auto* dump_opt = app.add_option("--dump", dump.channels,
                                  "instead of the summary, print these channels' messages decoded, one JSON "
                                  "object a line (t_s, bus, channel, type, msg); ALL for every channel")
                       ->delimiter(',');
  app.add_option("--from", dump.from_s, "with --dump: from this many seconds after the log's first event")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--to", dump.to_s, "with --dump: up to this many seconds after the log's first event")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-array", dump.max_array, "with --dump: elements kept per array level")
      ->check(CLI::Range(1, 1 << 30));
  app.add_option(
      "--msgs-dir", msgs_dir,
      "directory of .lcm type definitions (default: the log's recorded ones, else those built in)");
  CLI11_PARSE(app, argc, argv);
  try {
    const auto reg = juggler::tools::registry_for_log(log_path, msgs_dir);
    if (*dump_opt) {
      if (dump.channels.size() == 1 && dump.channels[0] == "ALL") dump.channels.clear();
      const auto n = juggler::tools::dump_log(log_path, reg, dump, std::cout);
      if (n.undecodable) std::cerr << "juggler-report: " << n.undecodable << " messages did not decode\n";
      return 0;
    }
    const auto summary = juggler::tools::summarize_log(log_path, reg);
    if (json)
      std::cout << juggler::tools::to_json(summary).dump(2) << std::endl;
    else
      std::cout << juggler::tools::to_text(summary);
    if (summary.damaged) {
      std::cerr << "juggler-report: damaged log, partial report: " << summary.damage << "\n";
      return 3;
    }
  } catch (const juggler::lcmtypes::LogUnreadable& e) {
    std::cerr << "juggler-report: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "juggler-report: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
