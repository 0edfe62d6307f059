// Figure / Axes drawing with OpenCV primitives (antialiased lines, Hershey text).
#include "tools/logtools/figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace juggler::plot {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

std::string tick_label(double v, double step) {
  char buf[32];
  if (std::abs(v) < step * 1e-6) v = 0;
  const int decimals = step >= 1 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  if (std::abs(v) >= 1e5 || (std::abs(v) < 1e-3 && v != 0))
    std::snprintf(buf, sizeof buf, "%.1e", v);
  else
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void dashed_line(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& c) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const int n = std::max(1, static_cast<int>(len / 6));
  for (int i = 0; i < n; i += 2) {
    const double t0 = static_cast<double>(i) / n, t1 = std::min(1.0, static_cast<double>(i + 1) / n);
    cv::line(img, a + (b - a) * t0, a + (b - a) * t1, c, 1, cv::LINE_AA);
  }
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double t = std::ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) ticks.push_back(t);
  return ticks;
}

void Axes::data_range(cv::Vec2d& x, cv::Vec2d& y) const {
  const double inf = std::numeric_limits<double>::infinity();
  double x0 = inf, x1 = -inf, y0 = inf, y1 = -inf;
  for (const auto& s : series_)
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  for (const auto& b : bars_) {
    if (b.edges.size() < 2) continue;
    x0 = std::min(x0, b.edges.front());
    x1 = std::max(x1, b.edges.back());
    y0 = std::min(y0, 0.0);
    for (double c : b.counts) y1 = std::max(y1, c);
  }
  for (const auto& h : hlines_) {
    y0 = std::min(y0, h.value);
    y1 = std::max(y1, h.value);
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  if (!std::isfinite(y0)) y0 = 0, y1 = 1;
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) {
    const double pad = std::max(1e-6, std::abs(y0) * 0.1);
    y0 -= pad, y1 += pad;
  }
  const double pad = 0.05 * (y1 - y0);
  x = fixed_x_ ? xlim_ : cv::Vec2d(x0, x1);
  y = fixed_y_ ? ylim_ : cv::Vec2d(y0 - pad, y1 + pad);
}

void Axes::draw(cv::Mat& img, const cv::Rect& area) const {
  const int left = 62, right = 12, top = title.empty() ? 10 : 24, bottom = xlabel.empty() ? 22 : 36;
  const cv::Rect plot(area.x + left, area.y + top, std::max(10, area.width - left - right),
                      std::max(10, area.height - top - bottom));
  cv::Vec2d xr, yr;
  data_range(xr, yr);
  auto px = [&](double x) {
    return plot.x + static_cast<int>(std::lround((x - xr[0]) / (xr[1] - xr[0]) * plot.width));
  };
  auto py = [&](double y) {
    return plot.y + plot.height - static_cast<int>(std::lround((y - yr[0]) / (yr[1] - yr[0]) * plot.height));
  };
  cv::rectangle(img, plot, cv::Scalar(252, 252, 252), cv::FILLED);
  const auto xt = nice_ticks(xr[0], xr[1], std::max(2, plot.width / 90));
  const auto yt = nice_ticks(yr[0], yr[1], std::max(2, plot.height / 40));
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double t : xt) {
    cv::line(img, {px(t), plot.y}, {px(t), plot.y + plot.height}, cv::Scalar(225, 225, 225), 1);
    const std::string l = tick_label(t, xstep);
    int base = 0;
    const auto sz = cv::getTextSize(l, kFont, 0.38, 1, &base);
    cv::putText(img, l, {px(t) - sz.width / 2, plot.y + plot.height + 14}, kFont, 0.38, color::kBlack, 1,
                cv::LINE_AA);
  }
  for (double t : yt) {
    cv::line(img, {plot.x, py(t)}, {plot.x + plot.width, py(t)}, cv::Scalar(225, 225, 225), 1);
    const std::string l = tick_label(t, ystep);
    int base = 0;
    const auto sz = cv::getTextSize(l, kFont, 0.38, 1, &base);
    cv::putText(img, l, {plot.x - sz.width - 4, py(t) + 4}, kFont, 0.38, color::kBlack, 1, cv::LINE_AA);
  }
  // Clip drawing to the plot rectangle by drawing into a sub-image with shifted coordinates.
  cv::Mat canvas = img(plot);
  const cv::Point off(plot.x, plot.y);
  for (const auto& b : bars_)
    for (size_t i = 0; i + 1 < b.edges.size() && i < b.counts.size(); ++i) {
      if (b.counts[i] <= 0) continue;
      const double w = b.edges[i + 1] - b.edges[i];
      const int x0 = px(b.edges[i] + b.gap * w), x1 = px(b.edges[i + 1] - b.gap * w);
      cv::rectangle(canvas, cv::Point(x0, py(b.counts[i])) - off,
                    cv::Point(std::max(x0 + 1, x1 - 1), py(0)) - off, b.color, cv::FILLED);
    }
  for (const auto& s : series_) {
    const size_t n = std::min(s.x.size(), s.y.size());
    if (s.dots) {
      for (size_t i = 0; i < n; ++i)
        if (std::isfinite(s.y[i]))
          cv::circle(canvas, cv::Point(px(s.x[i]), py(s.y[i])) - off, 3, s.color, cv::FILLED, cv::LINE_AA);
      continue;
    }
    // Min/max decimation per pixel column keeps long series readable and fast.
    std::vector<cv::Point> pts;
    pts.reserve(std::min(n, static_cast<size_t>(4 * plot.width + 4)));
    int col = std::numeric_limits<int>::min(), lo = 0, hi = 0, first = 0, last = 0;
    auto flush = [&]() {
      if (col == std::numeric_limits<int>::min()) return;
      pts.emplace_back(col - off.x, first - off.y);
      pts.emplace_back(col - off.x, lo - off.y);
      pts.emplace_back(col - off.x, hi - off.y);
      pts.emplace_back(col - off.x, last - off.y);
    };
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      const int c = px(s.x[i]), r = py(s.y[i]);
      if (c != col) {
        flush();
        col = c;
        lo = hi = first = r;
      }
      lo = std::min(lo, r);
      hi = std::max(hi, r);
      last = r;
    }
    flush();
    if (pts.size() >= 2) cv::polylines(canvas, pts, false, s.color, s.thickness, cv::LINE_AA);
  }
  for (const auto& h : hlines_) {
    if (h.dashed)
      dashed_line(canvas, cv::Point(0, py(h.value) - off.y), cv::Point(plot.width, py(h.value) - off.y),
                  h.color);
    else
      cv::line(canvas, cv::Point(0, py(h.value) - off.y), cv::Point(plot.width, py(h.value) - off.y), h.color,
               1);
  }
  for (const auto& v : vlines_) {
    if (v.dashed)
      dashed_line(canvas, cv::Point(px(v.value) - off.x, 0), cv::Point(px(v.value) - off.x, plot.height),
                  v.color);
    else
      cv::line(canvas, cv::Point(px(v.value) - off.x, 0), cv::Point(px(v.value) - off.x, plot.height),
               v.color, 1);
  }
  cv::rectangle(img, plot, color::kBlack, 1);
  if (!title.empty())
    cv::putText(img, title, {plot.x, area.y + 16}, kFont, 0.45, color::kBlack, 1, cv::LINE_AA);
  if (!xlabel.empty()) {
    int base = 0;
    const auto sz = cv::getTextSize(xlabel, kFont, 0.4, 1, &base);
    cv::putText(img, xlabel, {plot.x + plot.width / 2 - sz.width / 2, plot.y + plot.height + 30}, kFont, 0.4,
                color::kBlack, 1, cv::LINE_AA);
  }
  if (!ylabel.empty()) {
    int base = 0;
    const auto sz = cv::getTextSize(ylabel, kFont, 0.4, 1, &base);
    cv::Mat text(sz.height + base + 4, sz.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(text, ylabel, {2, sz.height + 1}, kFont, 0.4, color::kBlack, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(text, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x = area.x + 2, y = plot.y + plot.height / 2 - rotated.rows / 2;
    if (x >= 0 && y >= 0 && x + rotated.cols <= img.cols && y + rotated.rows <= img.rows)
      rotated.copyTo(img(cv::Rect(x, y, rotated.cols, rotated.rows)));
  }
  // Legend, top right inside the plot.
  std::vector<std::pair<std::string, cv::Scalar>> entries;
  for (const auto& s : series_)
    if (!s.label.empty()) entries.emplace_back(s.label, s.color);
  for (const auto& b : bars_)
    if (!b.label.empty()) entries.emplace_back(b.label, b.color);
  for (const auto& h : hlines_)
    if (!h.label.empty()) entries.emplace_back(h.label, h.color);
  for (const auto& v : vlines_)
    if (!v.label.empty() &&
        std::none_of(entries.begin(), entries.end(), [&](const auto& e) { return e.first == v.label; }))
      entries.emplace_back(v.label, v.color);
  int w = 0;
  for (const auto& e : entries) {
    int base = 0;
    w = std::max(w, cv::getTextSize(e.first, kFont, 0.36, 1, &base).width);
  }
  int y = plot.y + 6;
  const int x = plot.x + plot.width - w - 30;
  if (!entries.empty())
    cv::rectangle(img, {x - 4, y - 2},
                  {plot.x + plot.width - 3, y + 14 * static_cast<int>(entries.size()) + 2},
                  cv::Scalar(255, 255, 255), cv::FILLED);
  for (const auto& e : entries) {
    cv::line(img, {x, y + 6}, {x + 18, y + 6}, e.second, 2, cv::LINE_AA);
    cv::putText(img, e.first, {x + 22, y + 10}, kFont, 0.36, color::kBlack, 1, cv::LINE_AA);
    y += 14;
  }
}

Figure::Figure(int rows, int cols, int width_px, int height_px, std::string title)
    : rows_(rows),
      cols_(cols),
      width_(width_px),
      height_(height_px),
      title_(std::move(title)),
      axes_(static_cast<size_t>(rows * cols)) {
  if (rows < 1 || cols < 1 || width_px < 100 || height_px < 100)
    throw std::invalid_argument("figure needs at least 1x1 panels and 100x100 pixels");
}

cv::Mat Figure::render() const {
  cv::Mat img(height_, width_, CV_8UC3, cv::Scalar(255, 255, 255));
  const int top = title_.empty() ? 0 : 30;
  if (!title_.empty()) cv::putText(img, title_, {10, 21}, kFont, 0.6, color::kBlack, 1, cv::LINE_AA);
  const int cw = width_ / cols_, ch = (height_ - top) / rows_;
  for (int r = 0; r < rows_; ++r)
    for (int c = 0; c < cols_; ++c) axes_[panel(r, c)].draw(img, cv::Rect(c * cw, top + r * ch, cw, ch));
  return img;
}

void Figure::save(const std::string& path) const {
  if (!cv::imwrite(path, render())) throw std::runtime_error("cannot write figure " + path);
}

}  // namespace juggler::plot
