#include "tools/latency/latency_figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "daemon/common/stats.hpp"

namespace juggler::latency {
namespace {

std::string with_p99(const Distribution& d) {
  if (d.sorted_us.empty()) return d.label + " (no samples)";
  char buf[64];
  std::snprintf(buf, sizeof buf, " (p99 %.0f us)",
                d.sorted_us[stats::percentile_rank(d.sorted_us.size(), 0.99)]);
  return d.label + buf;
}

void tails(plot::Axes& ax, const std::vector<Distribution>& ds) {
  for (const auto& d : ds) {
    if (d.sorted_us.empty()) continue;
    plot::Series s = tail_series(d);
    s.label = with_p99(d);
    s.thickness = 2;
    ax.add(std::move(s));
  }
  ax.hline({-2.0, plot::color::kGray, "p99", true});
  ax.hline({-3.0, plot::color::kGray, "p99.9", true});
  ax.ylabel = "log10 fraction above";
  ax.xlabel = "us";
}

}  // namespace

plot::Series tail_series(const Distribution& d) {
  plot::Series s;
  s.color = d.color;
  const auto& v = d.sorted_us;
  const double n = static_cast<double>(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i + 1 < v.size() && v[i + 1] == v[i])
      continue;  // the last of equal values: all of them are at or below
    const double above = n - static_cast<double>(i + 1);
    s.x.push_back(v[i]);
    s.y.push_back(std::log10(std::max(above, 1.0) / n));
  }
  return s;
}

void save_latency_figure(const std::string& path, const LatencyFigure& f) {
  plot::Figure fig(1, 3, 1800, 560, f.title);
  plot::Axes& clock = fig.at(0, 0);
  clock.title = "period jitter against cyclictest";
  tails(clock, f.clock);
  plot::Axes& turn = fig.at(0, 1);
  turn.title = "status-to-command against the bus round trip";
  tails(turn, f.turnaround);
  plot::Axes& hist = fig.at(0, 2);
  hist.title = "controller command-to-command period";
  hist.xlabel = "us";
  hist.ylabel = "log10 count";
  if (!f.period_us.empty()) {
    constexpr double kBin = 25;
    const double hi =
        std::max(2.0 * f.nominal_period_us, *std::max_element(f.period_us.begin(), f.period_us.end()));
    const auto bins = static_cast<std::size_t>(std::ceil(hi / kBin)) + 1;
    plot::Bars b;
    b.label = "periods (25 us bins)";
    b.counts.assign(bins, 0);
    for (std::size_t i = 0; i <= bins; ++i) b.edges.push_back(kBin * static_cast<double>(i));
    for (double p : f.period_us)
      b.counts[std::min(bins - 1, static_cast<std::size_t>(std::max(p, 0.0) / kBin))] += 1;
    for (double& c : b.counts) c = c > 0 ? std::log10(c) + 0.05 : 0;  // one sample shows as a sliver
    hist.bars(std::move(b));
    hist.vline({static_cast<double>(f.nominal_period_us), plot::color::kGreen, "period", true});
  }
  fig.save(path);
}

}  // namespace juggler::latency
