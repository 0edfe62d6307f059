// LogReader on intact, truncated, corrupted, empty and missing logs (written with lcm::LogFile), and a run's
// robot and lab logs read as one.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "tools/lcmtypes/log_reader.hpp"

using namespace juggler::lcmtypes;
namespace fs = std::filesystem;

namespace {

std::string temp_log(const std::string& tag) {
  return (fs::temp_directory_path() / ("juggler_test_" + tag + "_" + std::to_string(getpid()) + ".lcmlog"))
      .string();
}

//! Writes `n` events of 100 bytes on channel "CH<i%3>"; returns the file size.
int64_t write_log(const std::string& path, int n, int64_t t0 = 1000000, const std::string& prefix = "CH") {
  lcm::LogFile log(path, "w");
  std::vector<uint8_t> data(100);
  for (int i = 0; i < n; ++i) {
    lcm::LogEvent ev;
    ev.timestamp = t0 + 1000 * i;
    ev.channel = prefix + std::to_string(i % 3);
    ev.datalen = static_cast<int32_t>(data.size());
    data[0] = static_cast<uint8_t>(i);
    ev.data = data.data();
    log.writeEvent(&ev);
  }
  return 0;
}

template <class Reader>
int count(Reader& r) {
  int n = 0;
  while (r.next()) ++n;
  return n;
}

}  // namespace

TEST(LogReader, ReadsIntactLog) {
  const auto path = temp_log("intact");
  write_log(path, 50);
  LogReader r(path);
  EXPECT_EQ(count(r), 50);
  EXPECT_FALSE(r.damaged());
  EXPECT_EQ(r.good_end(), r.file_size());
  EXPECT_EQ(r.damage_description(), "");
  r.rewind();
  EXPECT_EQ(count(r), 50);
  fs::remove(path);
}

TEST(LogReader, TruncatedLogIsReadUpToTheBreak) {
  const auto path = temp_log("trunc");
  write_log(path, 50);
  const auto size = fs::file_size(path);
  const auto event_bytes = size / 50;
  fs::resize_file(path, size - event_bytes / 2);  // cut the last event in half
  LogReader r(path);
  EXPECT_EQ(count(r), 49);
  EXPECT_TRUE(r.truncated());
  EXPECT_EQ(r.good_end(), static_cast<int64_t>(49 * event_bytes));
  const std::string what = r.damage_description();
  EXPECT_NE(what.find("breaks at byte " + std::to_string(49 * event_bytes)), std::string::npos) << what;
  EXPECT_NE(what.find("after 49 complete events"), std::string::npos) << what;
  fs::remove(path);
}

TEST(LogReader, CorruptBytesInTheMiddleAreSkippedAndReported) {
  const auto path = temp_log("corrupt");
  write_log(path, 10);
  const auto event_bytes = static_cast<std::streamoff>(fs::file_size(path) / 10);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(3 * event_bytes);  // destroy the sync word of event 3
    f.write("\0\0\0\0", 4);
  }
  LogFileReader r(path);
  // only event 3 is lost: 0-2 and 4-9 read, the reader resynchronising on event 4's sync word
  EXPECT_EQ(count(r), 9);
  EXPECT_FALSE(r.truncated());
  ASSERT_EQ(r.gaps().size(), 1u);
  EXPECT_EQ(r.gaps()[0].offset, 3 * event_bytes);
  EXPECT_EQ(r.gaps()[0].bytes, event_bytes);
  EXPECT_NE(r.damage_description().find("skipped"), std::string::npos);
  fs::remove(path);
}

TEST(LogReader, MissingEmptyAndForeignFilesFailClearly) {
  EXPECT_THROW(LogReader("/nonexistent/x.lcmlog"), LogError);
  const auto path = temp_log("empty");
  { std::ofstream f(path); }
  try {
    LogReader r(path);
    FAIL();
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos);
  }
  {
    std::ofstream f(path);
    f << "this is not an LCM log, just some text\n";
  }
  LogReader r(path);
  try {
    r.next();
    FAIL();
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("no readable LCM event"), std::string::npos);
  }
  fs::remove(path);
}

TEST(LogReader, TheLabLogBesideARunsLogIsReadWithItInTimeOrder) {
  const auto path = temp_log("merged");
  const auto lab = lab_log_path(path);
  EXPECT_EQ(lab.substr(lab.size() - 11), ".lab.lcmlog");
  write_log(path, 20);                 // robot bus: 1.000 s, 1.001 s, ...
  write_log(lab, 10, 1000500, "LAB");  // lab bus: 1.0005 s, 1.0015 s, ...
  LogReader r(path);
  EXPECT_TRUE(r.has_lab_log());
  std::vector<std::pair<int64_t, bool>> seen;  // timestamp, from the lab log
  while (const auto* e = r.next()) {
    EXPECT_EQ(e->channel.rfind("LAB", 0) == 0, r.bus() == Bus::kLab) << e->channel;
    seen.push_back({e->timestamp, r.bus() == Bus::kLab});
  }
  ASSERT_EQ(seen.size(), 30u);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_LE(seen[i - 1].first, seen[i].first) << i;
  EXPECT_TRUE(seen[1].second);  // 1.0005 s: the lab's first, between the robot's first two
  EXPECT_FALSE(seen.back().second);
  EXPECT_EQ(r.events_read(), 30);
  EXPECT_EQ(r.good_end(), r.file_size());
  r.rewind();
  EXPECT_EQ(count(r), 30);
  fs::remove(lab);
  LogReader alone(path);  // no lab log: the robot log alone
  EXPECT_FALSE(alone.has_lab_log());
  EXPECT_EQ(count(alone), 20);
  fs::remove(path);
}

TEST(LogReader, TheCameraLogIsReadWithTheRobotLogEvenWithoutALabLog) {
  const auto path = temp_log("cameras");
  const auto cams = camera_log_path(path);
  EXPECT_EQ(cams.substr(cams.size() - 15), ".cameras.lcmlog");
  write_log(path, 5);                      // robot bus: 1.000 s ... 1.004 s
  write_log(cams, 3, 1000250, "CAMERA_");  // the camera port: 1.00025 s, 1.00125 s, 1.00225 s
  LogReader r(path);
  EXPECT_FALSE(r.has_lab_log());
  EXPECT_TRUE(r.has_camera_log());
  int from_cameras = 0;
  while (const auto* e = r.next()) {
    EXPECT_EQ(e->channel.rfind("CAMERA_", 0) == 0, r.bus() == Bus::kCameras) << e->channel;
    from_cameras += r.bus() == Bus::kCameras;
  }
  EXPECT_EQ(from_cameras, 3);
  EXPECT_EQ(r.events_read(), 8);
  fs::remove(cams);
  fs::remove(path);
}
