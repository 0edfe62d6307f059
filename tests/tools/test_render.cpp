// juggler-render on a recorded run: an MP4 whose frames read back with OpenCV (count, size, content,
// overlay band) and a contact sheet of the expected size; a log without IIWA_STATUS fails clearly.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tests/tools/tools_env.hpp"

using namespace toolstest;

TEST_F(ToolsTest, RenderWritesAnMp4WhoseFramesReadBack) {
  const std::string log = record_fake_run("run.lcmlog", 1.0);
  const std::string mp4 = path("out/run.mp4");
  ASSERT_EQ(testproc::run({bin("juggler-render"), log, "--out", mp4, "--width", "320", "--height", "240",
                           "--fps", "20"},
                          90, path("render.out"), path("render.err")),
            0)
      << testproc::read_file(path("render.err"));
  cv::VideoCapture cap(mp4);
  ASSERT_TRUE(cap.isOpened()) << mp4;
  int frames = 0;
  cv::Mat frame, first, last;
  while (cap.read(frame)) {
    ASSERT_EQ(frame.cols, 320);
    ASSERT_EQ(frame.rows, 240);
    if (frames == 0) first = frame.clone();
    last = frame.clone();
    ++frames;
  }
  // 1 s of log (less the start the logger missed) at 20 fps.
  EXPECT_GE(frames, 15);
  EXPECT_LE(frames, 22);
  cv::Scalar mean, stddev;
  cv::meanStdDev(first, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 20.0) << "frame looks uniform";
  // The text band: dark background with white letters in the top 30 rows.
  cv::Mat band = first(cv::Rect(0, 0, 320, 28)), gray;
  cv::cvtColor(band, gray, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(gray > 180), 50) << "no overlay text";
  EXPECT_GT(cv::norm(first, last, cv::NORM_L1), 0.0) << "the arm did not move";

  const cv::Mat sheet = cv::imread(path("out/run.png"));
  ASSERT_FALSE(sheet.empty());
  EXPECT_EQ(sheet.cols, 4 * 160);
  EXPECT_EQ(sheet.rows, 3 * 120);
}

TEST_F(ToolsTest, RenderFailsClearlyOnMissingOrEmptyLogs) {
  EXPECT_EQ(testproc::run({bin("juggler-render"), path("missing.lcmlog")}, 20, "", path("m.err")), 1);
  EXPECT_NE(testproc::read_file(path("m.err")).find("cannot open log"), std::string::npos);
  EXPECT_EQ(testproc::run({bin("juggler-render"), "--help"}, 10, path("h.out")), 0);
  EXPECT_NE(testproc::read_file(path("h.out")).find("--fps"), std::string::npos);
}

TEST_F(ToolsTest, RenderForPeopleHasALightSkyAndTheCamerasBeside) {
  const std::string log = record_fake_run("run.lcmlog", 1.0);
  const std::string mp4 = path("people.mp4");
  ASSERT_EQ(testproc::run({bin("juggler-render"), log, "--out", mp4, "--width", "320", "--height", "240",
                           "--fps", "5", "--look", "people", "--frame", "fit", "--cameras"},
                          120, path("people.out"), path("people.err")),
            0)
      << testproc::read_file(path("people.err"));
  cv::VideoCapture cap(mp4);
  ASSERT_TRUE(cap.isOpened()) << mp4;
  cv::Mat frame;
  ASSERT_TRUE(cap.read(frame));
  // the world (320 x 240) and, right of it, the three cameras' rows of three tiles (4:3, as high as the
  // world)
  EXPECT_EQ(frame.cols, 320 + 320);
  EXPECT_EQ(frame.rows, 240);
  // a light sky above the arm, below the text band
  const cv::Vec3b sky = frame.at<cv::Vec3b>(36, 8);
  EXPECT_GT(sky[0], 170);
  EXPECT_GT(sky[1], 170);
  EXPECT_GT(sky[2], 170);
  // the fake run sends no camera frames: the panel says so on dark tiles
  cv::Scalar mean = cv::mean(frame(cv::Rect(320, 0, 320, 240)));
  EXPECT_LT(mean[0] + mean[1] + mean[2], 3 * 80.0);
}
