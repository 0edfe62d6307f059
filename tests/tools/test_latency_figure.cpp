// The latency figure: the tail of a sample is the fraction above each value, on a log scale, and the figure
// is written as a PNG of its size.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "tools/latency/latency_figure.hpp"

namespace juggler::latency {
namespace {

TEST(LatencyFigure, TheTailIsTheFractionAboveEachDistinctValue) {
  const Distribution d{"x", {1, 2, 2, 2, 5}};
  const plot::Series s = tail_series(d);
  ASSERT_EQ(s.x, (std::vector<double>{1, 2, 5}));
  ASSERT_EQ(s.y.size(), 3u);
  EXPECT_NEAR(s.y[0], std::log10(4.0 / 5), 1e-12);  // 4 of 5 above 1
  EXPECT_NEAR(s.y[1], std::log10(1.0 / 5), 1e-12);  // 1 above 2
  EXPECT_NEAR(s.y[2], std::log10(1.0 / 5), 1e-12);  // none above the maximum: drawn at the resolution, 1 / n
  EXPECT_TRUE(tail_series(Distribution{"empty", {}}).x.empty());
}

TEST(LatencyFigure, IsWrittenAsAPngOfItsSize) {
  LatencyFigure f;
  f.title = "test";
  for (int i = 0; i < 1000; ++i) f.period_us.push_back(1000 + (i % 7) * 10.0);
  f.clock = {{"a", {1, 2, 3, 40}, plot::color::kBlue}};
  f.turnaround = {{"b", {100, 200}, plot::color::kBlack}};
  const std::string path = testing::TempDir() + "latency_figure_test.png";
  save_latency_figure(path, f);
  const cv::Mat img = cv::imread(path);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 1800);
  EXPECT_EQ(img.rows, 560);
  std::remove(path.c_str());
  EXPECT_THROW(save_latency_figure("/nonexistent-folder/x.png", f), std::runtime_error);
}

}  // namespace
}  // namespace juggler::latency
