// juggler-report and juggler-plot on a recorded run: counts, catches/drops, controller timing, errors,
// truncated and corrupt logs; PNG figures of the expected sizes with something drawn on them.
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "tests/tools/tools_env.hpp"

using namespace toolstest;

namespace {

//! Share of pixels that are not (near) white.
double ink(const cv::Mat& img) {
  int n = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const auto& p = img.at<cv::Vec3b>(r, c);
      if (p[0] < 200 || p[1] < 200 || p[2] < 200) ++n;
    }
  return static_cast<double>(n) / (img.rows * img.cols);
}

}  // namespace

TEST_F(ToolsTest, ReportAndPlotOfARecordedRun) {
  const std::string log = record_fake_run("run.lcmlog", 2.0);
  ASSERT_EQ(
      testproc::run({bin("juggler-report"), "--json", log}, 30, path("report.json"), path("report.err")), 0)
      << testproc::read_file(path("report.err"));
  const auto r = nlohmann::json::parse(testproc::read_file(path("report.json")));
  EXPECT_TRUE(r["complete"].get<bool>());
  EXPECT_EQ(r["catches"], 1);
  EXPECT_EQ(r["releases"], 2);
  EXPECT_EQ(r["drops"], 1);
  EXPECT_EQ(r["channels"]["IIWA_STATUS"]["type"], "juggler.iiwa_status_t");
  EXPECT_NEAR(r["channels"]["IIWA_STATUS"]["rate_hz"].get<double>(), 1000.0, 250.0);
  EXPECT_NEAR(r["iiwa_status_period_utime"]["p50_ms"].get<double>(), 1.0, 1e-9);
  // Late robot-clock periods only where UDP lost a status (rare; a loaded 2-core machine).
  EXPECT_LE(r["iiwa_status_period_utime"]["late"].get<int>(), 20);
  EXPECT_GT(r["controller"]["reports"].get<int>(), 50);
  EXPECT_NEAR(r["controller"]["compute_us_p50"].get<double>(), 35.0, 1e-9);
  bool rejection = false;
  for (const auto& e : r["errors"])
    rejection |= e.get<std::string>().find("non-finite joint_torque[2]") != std::string::npos;
  EXPECT_TRUE(rejection) << r["errors"].dump();

  ASSERT_EQ(testproc::run({bin("juggler-report"), log}, 30, path("report.txt")), 0);
  const std::string text = testproc::read_file(path("report.txt"));
  EXPECT_NE(text.find("1 catches, 2 releases, 1 drops"), std::string::npos) << text;

  ASSERT_EQ(testproc::run({bin("juggler-plot"), log, "--out", path("plots")}, 60, path("plot.out"),
                          path("plot.err")),
            0)
      << testproc::read_file(path("plot.err"));
  const std::map<std::string, cv::Size> expected = {{"joints.png", {1800, 2000}},
                                                    {"torques.png", {1600, 1400}},
                                                    {"balls.png", {1600, 600}},
                                                    {"loop_period.png", {1600, 600}}};
  for (const auto& [name, size] : expected) {
    const std::string f = path("plots/" + name);
    ASSERT_TRUE(fs::exists(f)) << f;
    EXPECT_GT(fs::file_size(f), 20000u) << f;
    const cv::Mat img = cv::imread(f);
    ASSERT_FALSE(img.empty()) << f;
    EXPECT_EQ(img.cols, size.width) << f;
    EXPECT_EQ(img.rows, size.height) << f;
    EXPECT_GT(ink(img), 0.005) << f << " looks blank";
  }
}

TEST_F(ToolsTest, TruncatedLogGivesPartialReportAndClearMessage) {
  const std::string log = record_fake_run("run.lcmlog", 1.0);
  const std::string cut = path("cut.lcmlog");
  fs::copy_file(log, cut);
  const auto full = fs::file_size(cut);
  fs::resize_file(cut, full * 2 / 3 + 17);  // mid-event
  ASSERT_EQ(testproc::run({bin("juggler-report"), "--json", cut}, 30, path("cut.json"), path("cut.err")), 3);
  const auto r = nlohmann::json::parse(testproc::read_file(path("cut.json")));
  EXPECT_FALSE(r["complete"].get<bool>());
  const std::string damage = r["damage"];
  EXPECT_NE(damage.find("breaks at byte"), std::string::npos) << damage;
  EXPECT_NE(damage.find("of " + std::to_string(full * 2 / 3 + 17)), std::string::npos) << damage;
  EXPECT_NE(testproc::read_file(path("cut.err")).find("partial report"), std::string::npos);
  const int64_t n = r["channels"]["IIWA_STATUS"]["count"];
  EXPECT_GT(n, 300);
  EXPECT_LT(n, 900);
  // The text report says it too, and plot still draws the readable part (exit 3).
  ASSERT_EQ(testproc::run({bin("juggler-report"), cut}, 30, path("cut.txt"), path("cut2.err")), 3);
  EXPECT_NE(testproc::read_file(path("cut.txt")).find("WARNING: log"), std::string::npos);
  EXPECT_EQ(
      testproc::run({bin("juggler-plot"), cut, "--out", path("plots")}, 60, path("p.out"), path("p.err")), 3);
  EXPECT_TRUE(fs::exists(path("plots/joints.png")));
}

TEST_F(ToolsTest, MissingCorruptLogsAndHelp) {
  for (const char* verb : {"juggler-report", "juggler-plot"}) {
    EXPECT_EQ(testproc::run({bin(verb), path("missing.lcmlog")}, 10, "", path("m.err")), 1) << verb;
    EXPECT_NE(testproc::read_file(path("m.err")).find("cannot open log"), std::string::npos) << verb;
    { std::ofstream(path("text.lcmlog")) << "definitely not an LCM log\n"; }
    EXPECT_EQ(testproc::run({bin(verb), path("text.lcmlog")}, 10, "", path("t.err")), 3) << verb;
    EXPECT_NE(testproc::read_file(path("t.err")).find("no readable LCM event"), std::string::npos) << verb;
    EXPECT_EQ(testproc::run({bin(verb), "--help"}, 10, path("h.out")), 0) << verb;
    EXPECT_NE(testproc::read_file(path("h.out")).find("LOG"), std::string::npos) << verb;
  }
}

namespace {

//! Damage of one kind to a copy of `base`: 0 truncation, 1 a length field of one event rewritten, 2 random
//! bytes.
std::vector<char> damaged_copy(const std::vector<char>& base, const std::vector<int64_t>& events,
                               std::mt19937& rng, int kind) {
  std::vector<char> b = base;
  auto pick = [&rng](int64_t n) { return std::uniform_int_distribution<int64_t>(0, n - 1)(rng); };
  if (kind == 0) {
    b.resize(static_cast<std::size_t>(pick(static_cast<int64_t>(b.size()))));
  } else if (kind == 1) {
    const int64_t at = events[static_cast<std::size_t>(pick(static_cast<int64_t>(events.size())))] +
                       (pick(2) ? 20 : 24);  // the channel or the data length
    static const uint32_t kLengths[] = {0x7fffffffu, 0xffffffffu, 0x80000000u, 0u, 1u, 100000u};
    const uint32_t v = pick(2) ? kLengths[pick(6)] : static_cast<uint32_t>(rng());
    for (int i = 0; i < 4; ++i) b[static_cast<std::size_t>(at + i)] = static_cast<char>(v >> (24 - 8 * i));
  } else {
    const int64_t n = 1 + pick(16);
    for (int64_t i = 0; i < n; ++i)
      b[static_cast<std::size_t>(pick(static_cast<int64_t>(b.size())))] = static_cast<char>(rng());
  }
  return b;
}

void write_bytes(const std::string& path, const std::vector<char>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

}  // namespace

// 10 000 damaged copies of a recorded log (truncations, rewritten length fields, random bytes): the reader
// never crashes or reads past the file and accounts for it as damage; report, plot and replay, run as
// processes on a share of them, exit 0 or 3 (saying "damaged"), never crash.
TEST_F(ToolsTest, FuzzedLogsNeverCrashAToolAndAreCalledDamaged) {
  const std::string log = record_fake_run("run.lcmlog", 0.5);
  std::vector<char> base;
  std::vector<int64_t> events;
  {
    juggler::lcmtypes::LogReader reader(log);
    while (reader.next() && reader.good_end() < 64 * 1024) events.push_back(reader.good_end());
    ASSERT_GT(events.size(), 20u);
    events.pop_back();  // the offsets of the events after the first; the base ends after the last kept one
    std::ifstream in(log, std::ios::binary);
    base.resize(static_cast<std::size_t>(events.back()));
    in.read(base.data(), static_cast<std::streamsize>(base.size()));
    events.insert(events.begin(), 0);
    events.pop_back();
  }
  std::mt19937 rng(20261221);
  const std::string f = path("fuzz.lcmlog");
  int unreadable = 0, damaged = 0, tool_runs = 0;
  for (int i = 0; i < 10000; ++i) {
    const auto bytes = damaged_copy(base, events, rng, i % 3);
    if (bytes.empty()) continue;  // an empty file is refused as empty, not damaged
    write_bytes(f, bytes);
    try {
      juggler::lcmtypes::LogReader reader(f);
      int64_t read = 0;
      while (const auto* ev = reader.next()) {
        ASSERT_GE(ev->datalen, 0);
        ASSERT_LE(reader.good_end(), reader.file_size());
        ++read;
      }
      if (bytes != base) damaged += reader.damaged() ? 1 : 0;
      ASSERT_TRUE(reader.damaged() || read > 0);
    } catch (const juggler::lcmtypes::LogUnreadable&) {
      ++unreadable;
    }
    if (i % 200 == 0) {  // the tools themselves, as processes
      ++tool_runs;
      for (const std::vector<std::string>& cmd : {std::vector<std::string>{bin("juggler-report"), f},
                                                  {bin("juggler-plot"), f, "--out", path("fuzzplots")},
                                                  {bin("juggler-replay"), f, "--speed", "0", "-q"}}) {
        const int rc = testproc::run(cmd, 60, path("fuzz.out"), path("fuzz.err"));
        const std::string err = testproc::read_file(path("fuzz.err"));
        ASSERT_TRUE(rc == 0 || rc == 3) << cmd[0] << " case " << i << " exit " << rc << ": " << err;
        if (rc == 3) {
          EXPECT_NE(err.find("damaged"), std::string::npos) << cmd[0] << " case " << i << ": " << err;
        }
      }
    }
  }
  std::printf(
      "fuzz: 10000 cases, %d damaged and read past the damage, %d with nothing readable left, %d tool runs x "
      "3\n",
      damaged, unreadable, tool_runs);
  EXPECT_GT(damaged, 5000);
}
