// The figure of a latency run: the tails of each timing distribution (the fraction of samples above x, on a
// log scale, where jitter lives), side by side with the reference measured in the same run (cyclictest, the
// bus's round trip), and the controller's loop period histogram.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tools/logtools/figure.hpp"

namespace juggler::latency {

//! One timing distribution [us], sorted ascending.
struct Distribution {
  std::string label;
  std::vector<double> sorted_us;
  cv::Scalar color = plot::color::kBlue;
};

//! The tail of a sorted sample: x = each distinct value, y = log10 of the fraction of samples above it. The
//! largest value has no sample above it and is drawn at log10(1 / n), the resolution of the sample.
plot::Series tail_series(const Distribution& d);

struct LatencyFigure {
  std::string title;
  std::vector<Distribution> clock;  //!< period jitter: the simulator's, the controller's added, cyclictest
  std::vector<Distribution> turnaround;  //!< status-to-command against the bus's round trip
  std::vector<double> period_us;         //!< the controller's command-to-command intervals
  int nominal_period_us = 1000;
};

//! Draws the figure and writes it as PNG; throws std::runtime_error naming the path if it cannot.
void save_latency_figure(const std::string& path, const LatencyFigure& f);

}  // namespace juggler::latency
