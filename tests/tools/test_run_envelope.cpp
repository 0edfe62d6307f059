// The envelope juggler-run quotes in summary.json: the planner's real feasibility search on the iiwa 7, both
// profiles, and whether the run's apex is inside it.
#include <gtest/gtest.h>

#include "tools/run/envelope.hpp"

TEST(RunEnvelope, TwoBallsOnlyUnderTheSeedProfileAndHalfAMetreInside) {
  const auto e = juggler::run::envelope_json("iiwa7", 2, 0.5, "seed");
  EXPECT_EQ(e.at("balls"), 2);
  EXPECT_EQ(e.at("runs_under"), "seed");
  // the manufacturer profile has no two-ball pattern, and says what blocks it
  EXPECT_FALSE(e.at("manufacturer").at("exists").get<bool>());
  EXPECT_FALSE(e.at("manufacturer").at("blocked_by").get<std::string>().empty());
  EXPECT_FALSE(e.at("manufacturer").contains("apex_max_m"));
  // the seed profile has one, up to at least the run's apex, with its binding limit
  const auto& s = e.at("seed");
  ASSERT_TRUE(s.at("exists").get<bool>());
  EXPECT_GE(s.at("apex_max_m").get<double>(), 0.5);
  EXPECT_LT(s.at("apex_max_m").get<double>(), 1.0);
  EXPECT_FALSE(s.at("binding").get<std::string>().empty());
  EXPECT_TRUE(e.at("height_feasible").get<bool>()) << e.at("why");
  const std::string line = juggler::run::envelope_line(e);
  EXPECT_NE(line.find("manufacturer none"), std::string::npos) << line;
  EXPECT_NE(line.find("0.50 m inside"), std::string::npos) << line;
}

TEST(RunEnvelope, AnApexAboveTheEnvelopeIsOutsideWithTheReason) {
  const auto e = juggler::run::envelope_json("iiwa7", 2, 0.9, "seed");
  EXPECT_FALSE(e.at("height_feasible").get<bool>());
  EXPECT_FALSE(e.at("why").get<std::string>().empty());
  EXPECT_NE(juggler::run::envelope_line(e).find("OUTSIDE"), std::string::npos);
}

TEST(RunEnvelope, AnUnknownRobotThrows) {
  EXPECT_THROW(juggler::run::envelope_json("iiwa99", 1, 0.2, "seed"), std::exception);
}
