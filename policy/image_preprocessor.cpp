#include "policy/image_preprocessor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/errors.h"

namespace gnm {
namespace {

// Pillow (libImaging/Resample.c) keeps coefficients in fixed point with this many fraction bits.
constexpr int kPillowPrecisionBits = 32 - 8 - 2;
constexpr double kBicubicSupport = 2.0;
constexpr double kBicubicA = -0.5;
constexpr double kGnmAspect = 4.0 / 3.0;

double bicubicFilter(double x) {
  if (x < 0.0) x = -x;
  if (x < 1.0) return ((kBicubicA + 2.0) * x - (kBicubicA + 3.0)) * x * x + 1;
  if (x < 2.0) return (((x - 5) * x + 8) * x - 4) * kBicubicA;
  return 0.0;
}

struct Coefficients {
  int ksize = 0;
  std::vector<int> bounds;  // per output: first input index, count
  std::vector<int> weights;  // per output: ksize fixed-point weights
};

// Pillow's precompute_coeffs + normalize_coeffs_8bpc for the box [0, in_size).
Coefficients precompute(int in_size, int out_size) {
  Coefficients c;
  const double scale = static_cast<double>(in_size) / out_size;
  const double filterscale = scale < 1.0 ? 1.0 : scale;
  const double support = kBicubicSupport * filterscale;
  c.ksize = static_cast<int>(std::ceil(support)) * 2 + 1;
  c.bounds.resize(out_size * 2);
  c.weights.assign(static_cast<size_t>(out_size) * c.ksize, 0);
  std::vector<double> k(c.ksize);
  for (int xx = 0; xx < out_size; ++xx) {
    const double center = (xx + 0.5) * scale;
    const double ss = 1.0 / filterscale;
    int xmin = static_cast<int>(center - support + 0.5);
    if (xmin < 0) xmin = 0;
    int xmax = static_cast<int>(center + support + 0.5);
    if (xmax > in_size) xmax = in_size;
    xmax -= xmin;
    double ww = 0.0;
    for (int x = 0; x < xmax; ++x) {
      k[x] = bicubicFilter((x + xmin - center + 0.5) * ss);
      ww += k[x];
    }
    for (int x = 0; x < c.ksize; ++x) {
      double w = x < xmax ? (ww != 0.0 ? k[x] / ww : k[x]) : 0.0;
      const double fixed = w * (1 << kPillowPrecisionBits);
      c.weights[static_cast<size_t>(xx) * c.ksize + x] =
          static_cast<int>(w < 0 ? -0.5 + fixed : 0.5 + fixed);
    }
    c.bounds[xx * 2] = xmin;
    c.bounds[xx * 2 + 1] = xmax;
  }
  return c;
}

// torch.nn.functional.interpolate(mode="bilinear", align_corners=False) source taps for one axis.
struct BilinearTaps {
  std::vector<int> i0, i1;
  std::vector<float> l0, l1;
};

// Torch's taps as measured against torch 1.13: the scale is a float, the source index is
// computed in double, the weights are stored as float.
BilinearTaps bilinearTaps(int in_size, int out_size) {
  BilinearTaps t;
  const double scale = static_cast<double>(static_cast<float>(in_size) / static_cast<float>(out_size));
  for (int i = 0; i < out_size; ++i) {
    int i0 = i, i1 = i;
    float l1 = 0.0f;
    if (in_size != out_size) {
      const double src = std::max(scale * (i + 0.5) - 0.5, 0.0);
      i0 = static_cast<int>(src);
      l1 = static_cast<float>(std::clamp(src - i0, 0.0, 1.0));
      i1 = i0 + (i0 < in_size - 1 ? 1 : 0);
    }
    t.i0.push_back(i0);
    t.i1.push_back(i1);
    t.l1.push_back(l1);
    t.l0.push_back(1.0f - l1);
  }
  return t;
}

// Bilinear resize of a float RGB image exactly as torch computes it (both axes at once).
cv::Mat torchBilinearResize(const cv::Mat& f, int width, int height) {
  const BilinearTaps tx = bilinearTaps(f.cols, width), ty = bilinearTaps(f.rows, height);
  cv::Mat out(height, width, CV_32FC3);
  for (int y = 0; y < height; ++y) {
    const float* r0 = f.ptr<float>(ty.i0[y]);
    const float* r1 = f.ptr<float>(ty.i1[y]);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < width; ++x) {
      const int a = tx.i0[x] * 3, b = tx.i1[x] * 3;
      for (int c = 0; c < 3; ++c) {
        const float top = tx.l0[x] * r0[a + c] + tx.l1[x] * r0[b + c];
        const float bottom = tx.l0[x] * r1[a + c] + tx.l1[x] * r1[b + c];
        o[x * 3 + c] = ty.l0[y] * top + ty.l1[y] * bottom;
      }
    }
  }
  return out;
}

inline uchar clip8(int v) {
  const int shifted = v >> kPillowPrecisionBits;
  return static_cast<uchar>(shifted < 0 ? 0 : shifted > 255 ? 255 : shifted);
}

}  // namespace

ResizeMethod parseResizeMethod(const std::string& name) {
  if (name == "crop_4_3_bicubic") return ResizeMethod::kCrop43PillowBicubic;
  if (name == "resize_bilinear") return ResizeMethod::kTensorBilinear;
  throw InputError("unknown preprocess '" + name +
                   "'; expected crop_4_3_bicubic | resize_bilinear");
}

std::string toString(ResizeMethod method) {
  return method == ResizeMethod::kCrop43PillowBicubic ? "crop_4_3_bicubic" : "resize_bilinear";
}

cv::Mat ImagePreprocessor::centerCrop43(const cv::Mat& rgb) {
  const int w = rgb.cols, h = rgb.rows;
  int crop_w, crop_h;
  if (w > h) {
    crop_h = h;
    crop_w = static_cast<int>(h * kGnmAspect);
  } else {
    crop_w = w;
    crop_h = static_cast<int>(w / kGnmAspect);
  }
  cv::Mat src = rgb;
  int img_w = w, img_h = h;
  if (crop_w > w || crop_h > h) {  // torchvision pads with zeros before cropping
    const int left = crop_w > w ? (crop_w - w) / 2 : 0;
    const int top = crop_h > h ? (crop_h - h) / 2 : 0;
    const int right = crop_w > w ? (crop_w - w + 1) / 2 : 0;
    const int bottom = crop_h > h ? (crop_h - h + 1) / 2 : 0;
    cv::copyMakeBorder(rgb, src, top, bottom, left, right, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    img_w = src.cols;
    img_h = src.rows;
    if (img_w == crop_w && img_h == crop_h) return src;
  }
  // Python's round() rounds half to even; nearbyint does the same in the default mode.
  const int top = static_cast<int>(std::nearbyint((img_h - crop_h) / 2.0));
  const int left = static_cast<int>(std::nearbyint((img_w - crop_w) / 2.0));
  return src(cv::Rect(left, top, crop_w, crop_h)).clone();
}

cv::Mat ImagePreprocessor::pillowBicubicResize(const cv::Mat& rgb, int width, int height) {
  CV_Assert(rgb.type() == CV_8UC3);
  const bool need_h = width != rgb.cols;
  const bool need_v = height != rgb.rows;
  const Coefficients ch = precompute(rgb.cols, width);
  Coefficients cv_ = precompute(rgb.rows, height);
  cv::Mat current = rgb;
  if (need_h) {
    // Only the source rows the vertical pass will read, as Pillow does.
    const int first = cv_.bounds[0];
    const int last = cv_.bounds[height * 2 - 2] + cv_.bounds[height * 2 - 1];
    for (int i = 0; i < height; ++i) cv_.bounds[i * 2] -= first;
    cv::Mat tmp(last - first, width, CV_8UC3);
    for (int y = 0; y < tmp.rows; ++y) {
      const uchar* in = rgb.ptr<uchar>(y + first);
      uchar* out = tmp.ptr<uchar>(y);
      for (int xx = 0; xx < width; ++xx) {
        const int xmin = ch.bounds[xx * 2], xmax = ch.bounds[xx * 2 + 1];
        const int* k = &ch.weights[static_cast<size_t>(xx) * ch.ksize];
        int s0 = 1 << (kPillowPrecisionBits - 1), s1 = s0, s2 = s0;
        for (int x = 0; x < xmax; ++x) {
          const uchar* p = in + (x + xmin) * 3;
          s0 += p[0] * k[x];
          s1 += p[1] * k[x];
          s2 += p[2] * k[x];
        }
        out[xx * 3] = clip8(s0);
        out[xx * 3 + 1] = clip8(s1);
        out[xx * 3 + 2] = clip8(s2);
      }
    }
    current = tmp;
  }
  if (!need_v) return need_h ? current : rgb.clone();
  cv::Mat out(height, current.cols, CV_8UC3);
  for (int yy = 0; yy < height; ++yy) {
    const int ymin = cv_.bounds[yy * 2], ymax = cv_.bounds[yy * 2 + 1];
    const int* k = &cv_.weights[static_cast<size_t>(yy) * cv_.ksize];
    uchar* o = out.ptr<uchar>(yy);
    for (int xx = 0; xx < current.cols; ++xx) {
      int s0 = 1 << (kPillowPrecisionBits - 1), s1 = s0, s2 = s0;
      for (int y = 0; y < ymax; ++y) {
        const uchar* p = current.ptr<uchar>(y + ymin) + xx * 3;
        s0 += p[0] * k[y];
        s1 += p[1] * k[y];
        s2 += p[2] * k[y];
      }
      o[xx * 3] = clip8(s0);
      o[xx * 3 + 1] = clip8(s1);
      o[xx * 3 + 2] = clip8(s2);
    }
  }
  return out;
}

cv::Mat ImagePreprocessor::resizedRgb(const cv::Mat& bgr) const {
  if (bgr.empty()) throw InputError("empty image given to the model");
  cv::Mat rgb;
  switch (bgr.channels()) {
    case 3:
      cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
      break;
    case 4:
      cv::cvtColor(bgr, rgb, cv::COLOR_BGRA2RGB);
      break;
    case 1:
      cv::cvtColor(bgr, rgb, cv::COLOR_GRAY2RGB);
      break;
    default:
      throw InputError("image has " + std::to_string(bgr.channels()) +
                       " channels; expected 3 (BGR), 4 (BGRA) or 1 (grey)");
  }
  if (rgb.depth() != CV_8U) throw InputError("image must be 8-bit per channel");
  if (spec_.method == ResizeMethod::kCrop43PillowBicubic)
    return pillowBicubicResize(centerCrop43(rgb), spec_.width, spec_.height);
  // v / 255.0f as torchvision's to_tensor divides (a multiply by 1/255 rounds differently).
  cv::Mat f(rgb.size(), CV_32FC3);
  for (int y = 0; y < rgb.rows; ++y) {
    const uchar* in = rgb.ptr<uchar>(y);
    float* o = f.ptr<float>(y);
    for (int i = 0; i < rgb.cols * 3; ++i) o[i] = static_cast<float>(in[i]) / 255.0f;
  }
  return torchBilinearResize(f, spec_.width, spec_.height);
}

void ImagePreprocessor::toPlanes(const cv::Mat& bgr, float* out) const {
  const cv::Mat resized = resizedRgb(bgr);
  const int plane = spec_.width * spec_.height;
  const bool is_float = resized.depth() == CV_32F;
  for (int y = 0; y < spec_.height; ++y) {
    for (int x = 0; x < spec_.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        const float v = is_float ? resized.ptr<float>(y)[x * 3 + c]
                                 : resized.ptr<uchar>(y)[x * 3 + c] / 255.0f;
        out[c * plane + y * spec_.width + x] = (v - spec_.mean[c]) / spec_.std[c];
      }
    }
  }
}

}  // namespace gnm
