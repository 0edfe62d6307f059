// Small plotting library on OpenCV: a grid of axes with lines, markers, limit lines and histograms,
// drawn to a cv::Mat and saved as PNG. Enough for engineering figures; knows nothing of LCM.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace juggler::plot {

//! Colours (BGR) used across the figures.
namespace color {
const cv::Scalar kBlue{180, 100, 30}, kOrange{20, 130, 240}, kGreen{60, 160, 40}, kRed{40, 40, 210},
    kGray{150, 150, 150}, kBlack{30, 30, 30}, kPurple{160, 60, 130};
}

//! One plotted line (x and y of equal length).
struct Series {
  std::vector<double> x, y;
  cv::Scalar color = color::kBlue;
  std::string label;
  int thickness = 1;
  bool dots = false;  //!< draw points instead of a polyline
};

//! A vertical (event) or horizontal (limit) line.
struct RefLine {
  double value = 0;
  cv::Scalar color = color::kGray;
  std::string label;
  bool dashed = true;
};

//! Histogram bars: counts[i] over [edges[i], edges[i+1]).
struct Bars {
  std::vector<double> edges, counts;
  cv::Scalar color = color::kBlue;
  std::string label;
  double gap = 0.0;  //!< fraction of each bin left empty on either side (0 = touching bars)
};

//! One panel with its own data ranges.
class Axes {
 public:
  std::string title, xlabel, ylabel;
  void add(Series s) { series_.push_back(std::move(s)); }
  void vline(RefLine l) { vlines_.push_back(std::move(l)); }
  void hline(RefLine l) { hlines_.push_back(std::move(l)); }
  void bars(Bars b) { bars_.push_back(std::move(b)); }
  //! Fixes the x range instead of fitting the data.
  void set_xlim(double lo, double hi) {
    xlim_ = {lo, hi};
    fixed_x_ = true;
  }
  //! Fixes the y range instead of fitting the data.
  void set_ylim(double lo, double hi) {
    ylim_ = {lo, hi};
    fixed_y_ = true;
  }
  //! True when nothing was added.
  bool empty() const { return series_.empty() && bars_.empty(); }
  //! Draws into `area` of `img`.
  void draw(cv::Mat& img, const cv::Rect& area) const;

 private:
  void data_range(cv::Vec2d& x, cv::Vec2d& y) const;
  std::vector<Series> series_;
  std::vector<RefLine> vlines_, hlines_;
  std::vector<Bars> bars_;
  cv::Vec2d xlim_{0, 1}, ylim_{0, 1};
  bool fixed_x_ = false, fixed_y_ = false;
};

//! A rows x cols grid of axes with a title, rendered at width x height pixels.
class Figure {
 public:
  Figure(int rows, int cols, int width_px, int height_px, std::string title);
  //! Panel at (row, col).
  Axes& at(int row, int col) { return axes_.at(panel(row, col)); }
  //! The figure as a BGR image of width x height.
  cv::Mat render() const;
  //! Renders and writes a PNG; throws std::runtime_error naming the path on failure.
  void save(const std::string& path) const;

 private:
  //! Index of panel (row, col) in axes_ (row-major).
  size_t panel(int row, int col) const {
    const int i = row * cols_ + col;
    return static_cast<size_t>(i);
  }
  int rows_, cols_, width_, height_;
  std::string title_;
  std::vector<Axes> axes_;
};

//! "Nice" tick positions covering [lo, hi] (about `target` of them, steps of 1, 2 or 5 x 10^k).
std::vector<double> nice_ticks(double lo, double hi, int target = 5);

}  // namespace juggler::plot
