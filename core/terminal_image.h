#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace gnm {

// Pictures in a terminal with 24-bit colour: each character cell shows two pixels stacked, the
// upper one as the foreground colour of an upper half block (U+2580) and the lower one as the
// background. The image is scaled (area averaging) to fit max_cols x max_rows cells with its
// aspect kept (a cell is one pixel wide and two tall). Each line ends with a colour reset and
// '\n'. An 8-bit BGR (or grey) image is expected.
std::string halfBlockImage(const cv::Mat& image, int max_cols, int max_rows);

struct TerminalSize {
  int cols = 80;
  int rows = 24;
};
// The size of the terminal on `fd`, if it is one.
std::optional<TerminalSize> terminalSize(int fd);

}  // namespace gnm
