#pragma once

// A test double for mapping's DistanceModel (unit tests only). Images are tiny BGR squares that
// encode a place: blue = x, green = y (grid units), red = heading (0 east, 1 north, 2 west,
// 3 south, times 60). The "model" predicts the forward steps from the context's newest image to
// the goal: the Manhattan grid distance when the goal lies ahead or beside on the same heading,
// kFar when it faces another way or lies behind. Embeddings are Gaussian bumps over an anchor
// grid plus the heading, so cosine similarity reflects nearness.
#include <cmath>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "mapping/distance_model.h"

namespace gnm::test {

struct Place {
  int x = 0, y = 0, heading = 0;
};

inline cv::Mat placeImage(Place p, int size = 8) {
  return cv::Mat(size, size, CV_8UC3, cv::Scalar(p.x, p.y, p.heading * 60));
}

inline Place placeOf(const cv::Mat& image) {
  const cv::Vec3b v = image.at<cv::Vec3b>(0, 0);
  return {v[0], v[1], v[2] / 60};
}

class FakeDistanceModel : public DistanceModel {
 public:
  static constexpr float kFar = 20.0f;

  explicit FakeDistanceModel(int context_length = 3) : context_length_(context_length) {}

  int contextLength() const override { return context_length_; }
  std::string name() const override { return "fake"; }

  static float distance(Place a, Place b) {
    if (a.heading != b.heading) return kFar;
    const int dx = b.x - a.x, dy = b.y - a.y;
    const int ahead = a.heading == 0 ? dx : a.heading == 1 ? dy : a.heading == 2 ? -dx : -dy;
    if (ahead < 0) return kFar;
    return static_cast<float>(std::min(kFar, float(std::abs(dx) + std::abs(dy))));
  }

  std::vector<float> distances(const std::vector<cv::Mat>& context,
                               const std::vector<cv::Mat>& goals) override {
    ++calls;
    pairs += goals.size();
    if (static_cast<int>(context.size()) != context_length_) ++bad_contexts;
    max_batch = std::max(max_batch, goals.size());
    const Place from = placeOf(context.back());
    std::vector<float> out;
    for (const auto& g : goals) out.push_back(distance(from, placeOf(g)) + noise);
    return out;
  }

  std::vector<float> embedding(const std::vector<cv::Mat>& context) override {
    ++embedding_calls;
    const Place p = placeOf(context.back());
    std::vector<float> e;
    for (int ax = 0; ax < 40; ax += 4)
      for (int ay = 0; ay < 40; ay += 4) {
        const double d2 = double(p.x - ax) * (p.x - ax) + double(p.y - ay) * (p.y - ay);
        e.push_back(static_cast<float>(std::exp(-d2 / 16.0)));
      }
    for (int h = 0; h < 4; ++h) e.push_back(h == p.heading ? 1.0f : 0.0f);
    return e;
  }

  int context_length_;
  float noise = 0.0f;
  std::size_t calls = 0, pairs = 0, embedding_calls = 0, bad_contexts = 0, max_batch = 0;
};

// The same places, from a model that offers no embeddings.
class NoEmbeddingModel : public FakeDistanceModel {
 public:
  std::vector<float> embedding(const std::vector<cv::Mat>&) override { return {}; }
};

}  // namespace gnm::test
