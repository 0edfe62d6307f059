// One percentile definition for every printed figure: the value at rank round(q (n - 1)) in sorted order.
#include <gtest/gtest.h>

#include <array>

#include "daemon/common/stats.hpp"

using juggler::stats::percentile;
using juggler::stats::percentile_in_place;

TEST(Stats, PercentileIsTheNearestRankOnQTimesNMinusOne) {
  const std::vector<double> five{5, 1, 4, 2, 3};
  EXPECT_EQ(percentile(five, 0.0), 1);
  EXPECT_EQ(percentile(five, 0.5), 3);
  EXPECT_EQ(percentile(five, 1.0), 5);
  EXPECT_EQ(percentile(five, 0.6), 3);   // rank round(2.4) = 2
  EXPECT_EQ(percentile(five, 0.65), 4);  // rank round(2.6) = 3
  std::vector<float> hundred(100);
  for (int i = 0; i < 100; ++i) hundred[i] = static_cast<float>(100 - i);
  EXPECT_EQ(percentile(hundred, 0.99), 99);  // rank round(98.01) = 98 of 1..100
  EXPECT_EQ(percentile(std::vector<double>{}, 0.5), 0);
  EXPECT_EQ(percentile(five, 2.0), 5) << "q beyond [0, 1] is clamped";
}

TEST(Stats, InPlaceOnAPrefixOfAFixedArray) {
  std::array<double, 8> a{9, 9, 9, 9, 9, 9, 9, 9};
  a[0] = 3;
  a[1] = 1;
  a[2] = 2;
  EXPECT_EQ(percentile_in_place(a.begin(), a.begin() + 3, 0.5),
            2);  // the 9s after the prefix are not looked at
  EXPECT_EQ(percentile_in_place(a.begin(), a.begin(), 0.5), 0);
}
