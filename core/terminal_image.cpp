#include "core/terminal_image.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace gnm {
namespace {

void appendColor(std::string& out, bool background, const cv::Vec3b& bgr) {
  out += background ? "\x1b[48;2;" : "\x1b[38;2;";
  out += std::to_string(bgr[2]);
  out += ';';
  out += std::to_string(bgr[1]);
  out += ';';
  out += std::to_string(bgr[0]);
  out += 'm';
}

}  // namespace

std::string halfBlockImage(const cv::Mat& image, int max_cols, int max_rows) {
  if (image.empty() || max_cols < 1 || max_rows < 1) return {};
  cv::Mat bgr;
  if (image.channels() == 1)
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  else if (image.channels() == 4)
    cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
  else
    bgr = image;
  if (bgr.depth() != CV_8U) bgr.convertTo(bgr, CV_8U);
  const double scale = std::min({1.0, double(max_cols) / bgr.cols, 2.0 * max_rows / bgr.rows});
  const int w = std::max(1, static_cast<int>(std::floor(bgr.cols * scale)));
  const int h = std::max(1, static_cast<int>(std::floor(bgr.rows * scale)));
  cv::Mat fit;
  if (w != bgr.cols || h != bgr.rows)
    cv::resize(bgr, fit, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  else
    fit = bgr;
  std::string out;
  out.reserve(static_cast<std::size_t>(w) * ((h + 1) / 2) * 40);
  for (int y = 0; y < h; y += 2) {
    const cv::Vec3b* top = fit.ptr<cv::Vec3b>(y);
    const cv::Vec3b* bottom = y + 1 < h ? fit.ptr<cv::Vec3b>(y + 1) : nullptr;
    bool have = false;
    cv::Vec3b fg, bg;
    for (int x = 0; x < w; ++x) {
      const cv::Vec3b t = top[x];
      const cv::Vec3b b = bottom ? bottom[x] : cv::Vec3b(0, 0, 0);
      if (!have || t != fg) appendColor(out, false, t);
      if (!have || b != bg) appendColor(out, true, b);
      fg = t;
      bg = b;
      have = true;
      out += "\u2580";
    }
    out += "\x1b[0m\n";
  }
  return out;
}

std::optional<TerminalSize> terminalSize(int fd) {
  winsize ws{};
  if (!isatty(fd) || ioctl(fd, TIOCGWINSZ, &ws) != 0 || ws.ws_col == 0) return std::nullopt;
  return TerminalSize{ws.ws_col, ws.ws_row};
}

}  // namespace gnm
