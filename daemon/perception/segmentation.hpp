// Ball masks from the simulator's label image or, as a real camera needs, from colour (HSV thresholds).
#pragma once

#include <opencv2/core.hpp>

namespace juggler::perception {

//! HSV thresholds in OpenCV's 8-bit ranges (H 0..180, S and V 0..255). h_min > h_max wraps around red.
struct HsvThresholds {
  int h_min = 5, h_max = 25;
  int s_min = 120, s_max = 255;
  int v_min = 80, v_max = 255;
};

//! 255 where `label` (CV_16SC1) equals `ball_label`, else 0 (CV_8UC1).
cv::Mat ball_mask_from_labels(const cv::Mat& label, int ball_label);

//! 255 where the RGB image (CV_8UC3, R first) is inside the HSV thresholds (CV_8UC1).
cv::Mat ball_mask_from_hsv(const cv::Mat& rgb, const HsvThresholds& hsv);

//! Morphological clean-up in place: opening with a (2 open_px + 1) square, then erosion by erode_px.
void clean_mask(cv::Mat& mask, int open_px, int erode_px);

}  // namespace juggler::perception
