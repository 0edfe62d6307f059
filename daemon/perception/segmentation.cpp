#include "daemon/perception/segmentation.hpp"

#include <opencv2/imgproc.hpp>

namespace juggler::perception {

cv::Mat ball_mask_from_labels(const cv::Mat& label, int ball_label) {
  CV_Assert(label.type() == CV_16SC1);
  cv::Mat mask;
  cv::compare(label, cv::Scalar(ball_label), mask, cv::CMP_EQ);
  return mask;
}

cv::Mat ball_mask_from_hsv(const cv::Mat& rgb, const HsvThresholds& t) {
  CV_Assert(rgb.type() == CV_8UC3);
  cv::Mat hsv, mask;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
  if (t.h_min <= t.h_max) {
    cv::inRange(hsv, cv::Scalar(t.h_min, t.s_min, t.v_min), cv::Scalar(t.h_max, t.s_max, t.v_max), mask);
  } else {  // hue wraps (red)
    cv::Mat a, b;
    cv::inRange(hsv, cv::Scalar(t.h_min, t.s_min, t.v_min), cv::Scalar(180, t.s_max, t.v_max), a);
    cv::inRange(hsv, cv::Scalar(0, t.s_min, t.v_min), cv::Scalar(t.h_max, t.s_max, t.v_max), b);
    cv::bitwise_or(a, b, mask);
  }
  return mask;
}

void clean_mask(cv::Mat& mask, int open_px, int erode_px) {
  if (open_px > 0) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * open_px + 1, 2 * open_px + 1));
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, k);
  }
  if (erode_px > 0) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * erode_px + 1, 2 * erode_px + 1));
    cv::erode(mask, mask, k);
  }
}

}  // namespace juggler::perception
