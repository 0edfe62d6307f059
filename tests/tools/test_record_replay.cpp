// Record and replay through the real lcm-logger and lcm-logplayer, both ways, decoding every message:
// juggler-record's log plays with lcm-logplayer; juggler-replay's output records with lcm-logger.
#include <regex>

#include "tests/tools/tools_env.hpp"
#include "tools/logtools/metadata.hpp"

using namespace toolstest;

namespace {

//! Records the bus with the real lcm-logger while `play` runs; returns the new log's path.
std::string log_while(ToolsTest* t, const std::string& name, const std::vector<std::string>& play,
                      double extra_s, const std::string& dir) {
  std::string log = dir + "/" + name;
  auto logger = testproc::spawn({"lcm-logger", "-f", "-q", log}, dir + "/" + name + ".logger.out");
  ToolsTest::wait_until_logging(log);
  auto player = testproc::spawn(play, dir + "/" + name + ".play.out", dir + "/" + name + ".play.err");
  if (extra_s > 0) {
    testproc::sleep_s(extra_s);
    testproc::signal_group(player, SIGINT);
  }
  EXPECT_TRUE(testproc::wait_for(player, 30));
  EXPECT_EQ(player.code, 0) << testproc::read_file(dir + "/" + name + ".play.err");
  testproc::sleep_s(0.5);
  testproc::signal_group(logger, SIGINT);
  EXPECT_TRUE(testproc::wait_for(logger, 10));
  (void)t;
  return log;
}

void expect_counts_close(const std::map<std::string, int64_t>& a, const std::map<std::string, int64_t>& b,
                         double min_share) {
  SCOPED_TRACE("kept share " + std::to_string(min_share));
  for (const auto& [ch, n] : a) {
    if (ch == "PROBE") continue;  // the tests' logger handshake, published again for each new log
    ASSERT_TRUE(b.count(ch)) << "channel " << ch << " missing after replay";
    // UDP on a loaded machine may lose a share (1 - min_share) of a busy channel and a message or two of a
    // burst (the fake run publishes all 20 ONE_* types at once).
    EXPECT_GE(static_cast<double>(b.at(ch)), min_share * static_cast<double>(n) - 2.0) << ch;
    EXPECT_LE(b.at(ch), n) << ch;
  }
}

}  // namespace

TEST_F(ToolsTest, RecordThenReplayBothWaysThroughTheRealLcmTools) {
  const std::string log = record_fake_run("run.lcmlog", 1.5);
  const auto original = decode_all(log);
  ASSERT_GE(original.at("IIWA_STATUS"), 1400);
  EXPECT_EQ(original.at("SIM_EVENT"), 3);  // release, catch, release (1.5 s: no drop yet)

  // Metadata beside the log.
  const auto meta = juggler::tools::read_metadata(log);
  ASSERT_TRUE(meta.is_object());
  EXPECT_EQ(meta["git"]["revision"].get<std::string>().size() == 40 || meta["git"]["revision"] == "unknown",
            true);
  EXPECT_FALSE(meta["configs"].empty());
  EXPECT_FALSE(meta["msgs"].empty());
  EXPECT_TRUE(meta.contains("start_time_utc") && meta.contains("end_time_utc"));
  int64_t total = 0;
  for (const auto& [ch, n] : original) total += n;
  EXPECT_EQ(meta["events"].get<int64_t>(), total);
  EXPECT_EQ(meta["channels"]["IIWA_STATUS"].get<int64_t>(), original.at("IIWA_STATUS"));

  // Our log through Debian's lcm-logplayer into Debian's lcm-logger.
  const auto via_logplayer =
      decode_all(log_while(this, "logplayer.lcmlog", {"lcm-logplayer", "-s", "2", log}, 0, dir_.string()));
  // UDP on a loaded 2-core machine loses a few messages of a 1 kHz stream now and then (seen: 0.4-1.5 %).
  expect_counts_close(original, via_logplayer, 0.95);

  // juggler-replay into lcm-logger, and with a channel filter.
  const auto via_replay = decode_all(
      log_while(this, "replay.lcmlog", {bin("juggler-replay"), "-q", "--speed", "2", log}, 0, dir_.string()));
  expect_counts_close(original, via_replay, 0.95);
  const auto filtered = decode_all(log_while(
      this, "filtered.lcmlog", {bin("juggler-replay"), "-q", "--speed", "4", "--channels", "IIWA_.*", log}, 0,
      dir_.string()));
  for (const auto& [ch, n] : filtered)
    if (ch != "PROBE") {
      EXPECT_TRUE(std::regex_match(ch, std::regex("IIWA_.*"))) << ch;
    }
  EXPECT_GE(filtered.at("IIWA_STATUS"), 0.95 * static_cast<double>(original.at("IIWA_STATUS")));

  // --loop plays the log again and again until interrupted.
  const auto looped = decode_all(
      log_while(this, "looped.lcmlog",
                {bin("juggler-replay"), "-q", "--speed", "8", "--loop", "--channels", "SIM_EVENT", log}, 1.5,
                dir_.string()));
  EXPECT_GE(looped.at("SIM_EVENT"), 3 * original.at("SIM_EVENT"));
}

TEST_F(ToolsTest, ReplayOfDamagedAndMissingLogs) {
  const std::string log = record_fake_run("run.lcmlog", 0.5);
  const std::string cut = path("cut.lcmlog");
  fs::copy_file(log, cut);
  fs::resize_file(cut, fs::file_size(cut) - 50);
  EXPECT_EQ(testproc::run({bin("juggler-replay"), "-q", "--speed", "0", cut}, 20, "", path("cut.err")), 3);
  const std::string err = testproc::read_file(path("cut.err"));
  EXPECT_NE(err.find("breaks at byte"), std::string::npos) << err;

  EXPECT_EQ(testproc::run({bin("juggler-replay"), path("missing.lcmlog")}, 10, "", path("missing.err")), 1);
  EXPECT_NE(testproc::read_file(path("missing.err")).find("missing.lcmlog"), std::string::npos);
  { std::ofstream(path("text.lcmlog")) << "not a log\n"; }
  EXPECT_EQ(testproc::run({bin("juggler-replay"), path("text.lcmlog")}, 10, "", path("text.err")), 3);
  EXPECT_NE(testproc::read_file(path("text.err")).find("no readable LCM event"), std::string::npos);
  for (const char* verb : {"juggler-record", "juggler-replay"})
    EXPECT_EQ(testproc::run({bin(verb), "--help"}, 10, path("help.txt")), 0) << verb;
}
