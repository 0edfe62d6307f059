// Pieces of the log tools without processes: plot ticks and drawing, interval statistics, constant names,
// the derivative used for desired velocity, and the metadata helpers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <juggler/sim_event_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <sstream>

#include "msgs/lcm_schema.hpp"
#include "tools/lcmtypes/log_reader.hpp"
#include "tools/logtools/bus_recorder.hpp"
#include "tools/logtools/figure.hpp"
#include "tools/logtools/log_summary.hpp"
#include "tools/logtools/metadata.hpp"
#include "tools/logtools/run_data.hpp"

using namespace juggler;

TEST(Figure, NiceTicksCoverTheRangeInRoundSteps) {
  const auto t = plot::nice_ticks(0.0, 1.0, 5);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_NEAR(t[1] - t[0], 0.2, 1e-12);
  const auto u = plot::nice_ticks(-176.0, 176.0, 4);
  EXPECT_NEAR(u[1] - u[0], 100.0, 1e-9);
  EXPECT_GE(u.front(), -176.0);
  EXPECT_LE(u.back(), 176.0);
  EXPECT_TRUE(plot::nice_ticks(1.0, 1.0).empty());
  EXPECT_TRUE(plot::nice_ticks(0.0, NAN).empty());
}

TEST(Figure, RendersItsSizeAndDrawsTheSeriesColour) {
  plot::Figure f(1, 2, 400, 200, "test");
  plot::Series s;
  for (int i = 0; i <= 100; ++i) {
    s.x.push_back(i * 0.01);
    s.y.push_back(std::sin(6.28 * i * 0.01));
  }
  s.color = cv::Scalar(0, 0, 255);
  s.thickness = 2;
  f.at(0, 0).add(s);
  plot::Bars b{{0, 1, 2}, {3, 5}, cv::Scalar(255, 0, 0), "bars", 0.1};
  f.at(0, 1).bars(b);
  const cv::Mat img = f.render();
  EXPECT_EQ(img.cols, 400);
  EXPECT_EQ(img.rows, 200);
  int red = 0, blue = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const auto& p = img.at<cv::Vec3b>(r, c);
      red += (c < 200 && p[2] > 200 && p[0] < 80 && p[1] < 80);
      blue += (c >= 200 && p[0] > 200 && p[1] < 80 && p[2] < 80);
    }
  EXPECT_GT(red, 100);
  EXPECT_GT(blue, 1000);
  EXPECT_THROW(plot::Figure(0, 1, 400, 200, ""), std::invalid_argument);
  EXPECT_THROW(f.save("/nonexistent/dir/x.png"), std::exception);
}

TEST(LogSummary, IntervalStatsAndConstantNames) {
  std::vector<double> v(100, 1.0);
  v[10] = 5.0;
  const auto s = tools::interval_stats(v);
  EXPECT_EQ(s.n, 100);
  EXPECT_DOUBLE_EQ(s.p50_ms, 1.0);
  EXPECT_DOUBLE_EQ(s.max_ms, 5.0);
  EXPECT_EQ(s.late, 1);
  EXPECT_NEAR(s.mean_ms, 1.04, 1e-12);
  const auto reg = lcmtypes::load_project_types();
  EXPECT_EQ(tools::constant_name(reg, "juggler.sim_event_t", "TYPE_", 1), "CATCH");
  EXPECT_EQ(tools::constant_name(reg, "juggler.sim_event_t", "TYPE_", 3), "DROP");
  EXPECT_EQ(tools::constant_name(reg, "juggler.sim_event_t", "TYPE_", 99), "99");
  EXPECT_EQ(tools::constant_name(reg, "juggler.nope_t", "TYPE_", 1), "1");
}

TEST(LogDump, WritesTheChosenChannelsDecodedInTheirTimeRangeAndNamesWhatDoesNotDecode) {
  const auto path =
      (std::filesystem::temp_directory_path() / ("juggler_test_dump_" + std::to_string(getpid()) + ".lcmlog"))
          .string();
  {
    lcm::LogFile log(path, "w");
    auto write = [&](int64_t t_us, const std::string& channel, std::vector<uint8_t> bytes) {
      lcm::LogEvent ev;
      ev.timestamp = t_us;
      ev.channel = channel;
      ev.datalen = static_cast<int32_t>(bytes.size());
      ev.data = bytes.data();
      log.writeEvent(&ev);
    };
    for (int i = 0; i < 5; ++i) {
      juggler::sim_event_t m{};
      m.utime = 1000 * i;
      m.type = juggler::sim_event_t::TYPE_CATCH;
      m.ball_id = i;
      m.detail = "caught";
      std::vector<uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
      m.encode(b.data(), 0, static_cast<int>(b.size()));
      write(5000000 + 100000 * i, "SIM_EVENT", b);
      write(5000000 + 100000 * i + 1, "OTHER", b);
      if (i == 2) write(5000000 + 250000, "SIM_EVENT", {1, 2, 3, 4, 5, 6, 7, 8, 9});  // no known fingerprint
    }
  }
  const auto reg = lcmtypes::load_project_types();
  tools::DumpFilter f;
  f.channels = {"SIM_EVENT"};
  f.from_s = 0.1;
  f.to_s = 0.3;
  std::ostringstream out;
  const auto n = tools::dump_log(path, reg, f, out);
  EXPECT_EQ(n.written, 4);  // the events at 0.1, 0.2 and 0.3 s (both ends included) and the garbage at 0.25 s
  EXPECT_EQ(n.undecodable, 1);
  std::istringstream lines(out.str());
  std::vector<nlohmann::json> got;
  for (std::string line; std::getline(lines, line);) got.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(got.size(), 4u);
  EXPECT_NEAR(got[0]["t_s"].get<double>(), 0.1, 1e-9);
  EXPECT_EQ(got[0]["channel"], "SIM_EVENT");
  EXPECT_EQ(got[0]["bus"], "robot");
  EXPECT_EQ(got[0]["type"], "juggler.sim_event_t");
  EXPECT_EQ(got[0]["msg"]["ball_id"], 1);
  EXPECT_EQ(got[0]["msg"]["detail"], "caught");
  EXPECT_TRUE(got[2].contains("error")) << got[2].dump();
  EXPECT_EQ(got[1]["msg"]["ball_id"], 2);
  EXPECT_EQ(got[3]["msg"]["ball_id"], 3);
  tools::DumpFilter all;  // every channel, the whole log
  std::ostringstream out_all;
  EXPECT_EQ(tools::dump_log(path, reg, all, out_all).written, 11);
  std::filesystem::remove(path);
}

TEST(BusRecorder, WritesWhatTheBusCarriesAsAnLcmLogTheReadersRead) {
  const auto path = (std::filesystem::temp_directory_path() /
                     ("juggler_test_recorder_" + std::to_string(getpid()) + ".lcmlog"))
                        .string();
  const std::string url = "udpm://239.255.76.67:" + std::to_string(29000 + getpid() % 1000) + "?ttl=0";
  {
    tools::BusRecorder rec(url, "SIM_.*", path);
    lcm::LCM pub(url);
    ASSERT_TRUE(pub.good());
    juggler::sim_event_t m{};
    m.detail = "x";
    for (int i = 0; i < 20; ++i) {
      m.utime = i;
      pub.publish(i % 2 ? "SIM_EVENT" : "OTHER", &m);  // OTHER is not recorded
    }
    for (int k = 0; k < 50 && rec.events() < 10; ++k) rec.handle(20);
    rec.flush();
    EXPECT_EQ(rec.events(), 10);
    EXPECT_EQ(rec.counts().size(), 1u);
    EXPECT_EQ(rec.counts().at("SIM_EVENT"), 10);
  }
  lcmtypes::LogReader reader(path);
  int n = 0;
  int64_t last_ts = 0;
  while (const auto* ev = reader.next()) {
    EXPECT_EQ(ev->channel, "SIM_EVENT");
    EXPECT_GE(ev->timestamp, last_ts);  // arrival times, in order
    last_ts = ev->timestamp;
    juggler::sim_event_t back{};
    ASSERT_EQ(back.decode(ev->data, 0, ev->datalen), ev->datalen);
    EXPECT_EQ(back.utime, 2 * n + 1);
    ++n;
  }
  EXPECT_EQ(n, 10);
  EXPECT_FALSE(reader.damaged());
  EXPECT_THROW(tools::BusRecorder(url, ".*", "/nonexistent/dir/x.lcmlog"), std::runtime_error);
  std::filesystem::remove(path);
}

TEST(RunData, DerivativeOfALine) {
  const std::vector<double> t = {0, 0.001, 0.002, 0.003}, y = {0, 0.002, 0.004, 0.006};
  for (double d : tools::derivative(t, y)) EXPECT_NEAR(d, 2.0, 1e-9);
  EXPECT_EQ(tools::derivative({0, 0}, {1, 2})[0], 0.0);  // zero dt
}

TEST(Metadata, PathsTimeAndGit) {
  EXPECT_EQ(tools::metadata_path("a/b.lcmlog"), "a/b.lcmlog.json");
  const std::string now = tools::utc_now_iso();
  EXPECT_EQ(now.size(), 24u) << now;
  EXPECT_EQ(now.back(), 'Z');
  const auto git = tools::git_revision("/nonexistent");
  EXPECT_EQ(git["revision"], "unknown");
  EXPECT_THROW(tools::file_entry("/nonexistent/file.yaml"), std::runtime_error);
  EXPECT_TRUE(tools::read_metadata("/nonexistent/x.lcmlog").is_null());
  EXPECT_FALSE(tools::msgs_texts("").empty());
}
