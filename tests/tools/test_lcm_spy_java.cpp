// `tools/juggler lcm-spy` starts Debian's Java lcm-spy headless (xvfb-run) with the project's jar and finds
// every project type. Skipped where java, xvfb-run or lcm-spy are absent.
#include <regex>

#include "tests/tools/tools_env.hpp"

using namespace toolstest;

namespace {
bool on_path(const std::string& exe) {
  return testproc::run({"sh", "-c", "command -v " + exe}, 5, "/dev/null") == 0;
}
}  // namespace

TEST_F(ToolsTest, JavaLcmSpyStartsHeadlessAndFindsTheProjectTypes) {
  for (const char* exe : {"java", "xvfb-run", "lcm-spy"})
    if (!on_path(exe)) GTEST_SKIP() << exe << " not installed";
  const std::string jar = std::string(JUGGLER_BUILD_DIR) + "/msgs/juggler_msgs.jar";
  if (!fs::exists(jar)) GTEST_SKIP() << "no " << jar << " (javac missing at build time)";
  setenv("JUGGLER_BUILD_DIR", JUGGLER_BUILD_DIR, 1);
  auto spy =
      testproc::spawn({"xvfb-run", "-a", std::string(JUGGLER_SOURCE_DIR) + "/tools/juggler", "lcm-spy"},
                      path("lcm-spy.out"), path("lcm-spy.err"));
  const std::regex found("Found ([0-9]+) LCM types");
  std::smatch m;
  std::string out;
  for (int i = 0; i < 300; ++i) {
    testproc::sleep_s(0.1);
    out = testproc::read_file(path("lcm-spy.out")) + testproc::read_file(path("lcm-spy.err"));
    if (std::regex_search(out, m, found)) break;
  }
  testproc::signal_group(spy, SIGTERM);
  testproc::wait_for(spy, 10);
  ASSERT_TRUE(std::regex_search(out, m, found)) << out;
  const int n = std::stoi(m[1]);
  const int lcm_files = static_cast<int>(
      std::count_if(fs::directory_iterator(std::string(JUGGLER_SOURCE_DIR) + "/msgs"),
                    fs::directory_iterator(), [](const auto& e) { return e.path().extension() == ".lcm"; }));
  EXPECT_GE(n, lcm_files) << out;
  EXPECT_EQ(out.find("Exception"), std::string::npos) << out;
}
