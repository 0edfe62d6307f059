// ChannelStats: rate, bandwidth, interval mean, jitter and window trimming on synthetic arrival times.
#include <gtest/gtest.h>

#include "tools/lcmtypes/channel_stats.hpp"

using juggler::lcmtypes::ChannelStats;

TEST(ChannelStats, SteadyStreamHasItsRateAndNoJitter) {
  ChannelStats s(1.0);
  for (int i = 0; i <= 1000; ++i) s.add(10.0 + 0.001 * i, 100);
  EXPECT_EQ(s.count(), 1001);
  EXPECT_EQ(s.total_bytes(), 100100);
  EXPECT_NEAR(s.rate_hz(11.0), 1000.0, 2.0);
  EXPECT_NEAR(s.bandwidth_bps(11.0), 100000.0, 200.0);
  EXPECT_NEAR(s.mean_interval_ms(), 1.0, 1e-9);
  EXPECT_NEAR(s.jitter_ms(), 0.0, 1e-6);
  EXPECT_NEAR(s.average_rate_hz(), 1000.0, 1e-6);
  EXPECT_NEAR(s.rate_hz(20.0), 0.0, 1e-12);  // window moved past the stream
}

TEST(ChannelStats, AlternatingIntervalsGiveTheirStandardDeviation) {
  ChannelStats s(10.0);
  double t = 0.0;
  s.add(t, 1);
  for (int i = 0; i < 100; ++i) {
    t += (i % 2 == 0) ? 0.0005 : 0.0015;  // 0.5 ms, 1.5 ms: mean 1 ms, std 0.5 ms
    s.add(t, 1);
  }
  EXPECT_NEAR(s.mean_interval_ms(), 1.0, 1e-9);
  EXPECT_NEAR(s.jitter_ms(), 0.5, 0.01);
  EXPECT_NEAR(s.max_interval_ms(), 1.5, 1e-9);
}
