// juggler-spy against real udpm LCM: sees every project type (one of each published by the fake run),
// identifies it by fingerprint, decodes it, and measures the 1 kHz IIWA_STATUS stream.
#include "all_msgs.hpp"
#include "tests/tools/tools_env.hpp"

using namespace toolstest;

TEST_F(ToolsTest, SpySeesAndDecodesEveryProjectType) {
  auto spy =
      testproc::spawn({bin("juggler-spy"), "--once", "--seconds", "3", "--json", "--channel", "IIWA_STATUS"},
                      path("spy.json"), path("spy.err"));
  testproc::sleep_s(0.8);
  ASSERT_EQ(testproc::run({bin("juggler-test-fakerun"), "--seconds", "1"}, 20, path("fake.out")), 0);
  ASSERT_TRUE(testproc::wait_for(spy, 20));
  ASSERT_EQ(spy.code, 0) << testproc::read_file(path("spy.err"));
  const auto snap = nlohmann::json::parse(testproc::read_file(path("spy.json")));
  std::map<std::string, nlohmann::json> by_channel;
  for (const auto& c : snap["channels"]) by_channel[c["channel"]] = c;

  int types = 0;
  for_each_generated_type([&](auto, const char* name) {
    ++types;
    const std::string ch = std::string("ONE_") + (name + 8);
    ASSERT_TRUE(by_channel.count(ch)) << "spy did not see " << ch;
    EXPECT_EQ(by_channel[ch]["type"], name);
    EXPECT_GE(by_channel[ch]["decoded"].get<int>(), 1) << ch;
    EXPECT_EQ(by_channel[ch]["decoded"], by_channel[ch]["count"]) << ch;
    EXPECT_EQ(by_channel[ch]["decode_errors"], 0) << ch;
  });
  EXPECT_GE(types, 20);

  const auto& st = by_channel["IIWA_STATUS"];
  EXPECT_EQ(st["type"], "juggler.iiwa_status_t");
  EXPECT_GE(st["count"].get<int>(), 900);
  EXPECT_EQ(st["decoded"], st["count"]);
  EXPECT_NEAR(st["average_rate_hz"].get<double>(), 1000.0, 300.0);
  EXPECT_GT(st["bytes"].get<int64_t>(), 900 * 400);  // 7 x 7 doubles + header per message
  EXPECT_GE(st["jitter_ms"].get<double>(), 0.0);
  EXPECT_EQ(snap["last"]["num_joints"], 7);
  EXPECT_EQ(snap["last"]["joint_position_measured"].size(), 7u);
  EXPECT_EQ(by_channel["BALL_TRUTH"]["type"], "juggler.ball_truth_t");
}

TEST_F(ToolsTest, SpyTextSnapshotAndBadArguments) {
  auto spy =
      testproc::spawn({bin("juggler-spy"), "--once", "--seconds", "2"}, path("spy.txt"), path("spy.err"));
  testproc::sleep_s(0.5);
  ASSERT_EQ(testproc::run({bin("juggler-test-fakerun"), "--seconds", "0.5"}, 20, path("fake.out")), 0);
  ASSERT_TRUE(testproc::wait_for(spy, 20));
  const std::string text = testproc::read_file(path("spy.txt"));
  EXPECT_NE(text.find("IIWA_STATUS"), std::string::npos) << text;
  EXPECT_NE(text.find("juggler.iiwa_status_t"), std::string::npos) << text;
  EXPECT_EQ(testproc::run({bin("juggler-spy"), "--help"}, 10, path("help.txt")), 0);
  EXPECT_NE(testproc::read_file(path("help.txt")).find("--channel"), std::string::npos);
  EXPECT_NE(testproc::run({bin("juggler-spy"), "--json"}, 10, "", path("err.txt")),
            0);  // --json needs --once
  EXPECT_NE(
      testproc::run({bin("juggler-spy"), "--once", "--msgs-dir", "/nonexistent"}, 10, "", path("err2.txt")),
      0);
  EXPECT_NE(testproc::read_file(path("err2.txt")).find("/nonexistent"), std::string::npos);
}
