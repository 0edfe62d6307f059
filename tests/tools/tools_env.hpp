// Shared set-up of the tools' integration tests: a temp dir, a private LCM URL, and a recorded fake run.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <juggler/lockstep_ack_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/tools/proc.hpp"
#include "tools/lcmtypes/lcm_decode.hpp"
#include "tools/lcmtypes/log_reader.hpp"

namespace toolstest {

namespace fs = std::filesystem;

inline std::string bin(const std::string& name) { return std::string(JUGGLER_BIN_DIR) + "/" + name; }

//! Fresh temp directory per test and LCM_DEFAULT_URL set to a private port (inherited by children).
class ToolsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("juggler_tools_") + info->name() + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    url_ = testproc::private_lcm_url(static_cast<int>(std::hash<std::string>{}(info->name()) % 97));
    setenv("LCM_DEFAULT_URL", url_.c_str(), 1);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  //! Records `seconds` of the fake run with juggler-record; returns the log path.
  std::string record_fake_run(const std::string& name, double seconds) {
    std::string log = path(name);
    auto rec = testproc::spawn(
        {bin("juggler-record"), "--out", log, "--seconds", std::to_string(seconds + 1.6), "-q"},
        path(name + ".record.out"), path(name + ".record.err"));
    wait_until_logging(log);
    EXPECT_EQ(testproc::run({bin("juggler-test-fakerun"), "--seconds", std::to_string(seconds)}, seconds + 20,
                            path(name + ".fake.out")),
              0);
    EXPECT_TRUE(testproc::wait_for(rec, 20));
    EXPECT_EQ(rec.code, 0) << testproc::read_file(path(name + ".record.err"));
    return log;
  }

 public:
  //! Publishes PROBE messages until the logger writing `log` has recorded one (it is subscribed).
  static void wait_until_logging(const std::string& log, double timeout_s = 15) {
    lcm::LCM lcm;
    juggler::lockstep_ack_t probe{};
    probe.participant = "probe";
    for (double t = 0; t < timeout_s; t += 0.05) {
      lcm.publish("PROBE", &probe);
      testproc::sleep_s(0.05);
      std::error_code ec;
      if (fs::exists(log, ec) && fs::file_size(log, ec) > 0) {
        testproc::sleep_s(0.1);
        return;
      }
    }
    ADD_FAILURE() << "logger writing " << log << " recorded nothing in " << timeout_s << " s";
  }

 protected:
  fs::path dir_;
  std::string url_;
};

//! Per-channel message counts of a log, decoding every message with the project's types; fails the test on
//! an unknown fingerprint or a decode error.
inline std::map<std::string, int64_t> decode_all(const std::string& log) {
  static const auto reg = juggler::lcmtypes::load_project_types();
  std::map<std::string, int64_t> counts;
  juggler::lcmtypes::LogReader r(log);
  int64_t failures = 0;
  while (const auto* ev = r.next()) {
    ++counts[ev->channel];
    try {
      const auto d = juggler::lcmtypes::decode_message(reg, ev->data, static_cast<size_t>(ev->datalen));
      if (!d.type && failures++ < 5) ADD_FAILURE() << log << ": unknown type on " << ev->channel;
    } catch (const std::exception& e) {
      if (failures++ < 5) ADD_FAILURE() << log << ": " << ev->channel << ": " << e.what();
    }
  }
  EXPECT_FALSE(r.damaged()) << r.damage_description();
  EXPECT_EQ(failures, 0);
  return counts;
}

}  // namespace toolstest
