#include "core/terminal_image.h"

#include <gtest/gtest.h>

namespace gnm {
namespace {

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

TEST(TerminalImage, TwoPixelsPerCellInTrueColour) {
  cv::Mat img(2, 2, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = {10, 20, 30};  // BGR: the top-left pixel is rgb(30, 20, 10)
  img.at<cv::Vec3b>(1, 0) = {1, 2, 3};
  img.at<cv::Vec3b>(0, 1) = {10, 20, 30};
  img.at<cv::Vec3b>(1, 1) = {1, 2, 3};
  const std::string s = halfBlockImage(img, 80, 24);
  EXPECT_EQ(count(s, "\n"), 1);
  EXPECT_EQ(count(s, "\u2580"), 2);
  EXPECT_EQ(count(s, "\x1b[38;2;30;20;10m"), 1) << "same colours are not repeated";
  EXPECT_EQ(count(s, "\x1b[48;2;3;2;1m"), 1);
  EXPECT_NE(s.find("\x1b[0m\n"), std::string::npos) << "each line resets";
}

TEST(TerminalImage, FitsTheTerminalKeepingAspect) {
  const cv::Mat img(50, 100, CV_8UC3, cv::Scalar(0, 128, 255));
  const std::string s = halfBlockImage(img, 10, 100);
  EXPECT_EQ(count(s, "\n"), 3) << "10 x 5 pixels: three rows of cells";
  EXPECT_EQ(count(s, "\u2580"), 30);
  const std::string tall = halfBlockImage(img, 1000, 5);
  EXPECT_EQ(count(tall, "\n"), 5);
  EXPECT_EQ(halfBlockImage(cv::Mat(), 10, 10), "");
  const cv::Mat grey(4, 4, CV_8UC1, cv::Scalar(7));
  EXPECT_NE(halfBlockImage(grey, 10, 10).find("38;2;7;7;7m"), std::string::npos);
}

}  // namespace
}  // namespace gnm
