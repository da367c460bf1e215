#include "policy/navigator_model.h"

#include <algorithm>

#include "core/errors.h"

namespace gnm {
namespace {
bool sameImages(const std::vector<cv::Mat>& a, const std::vector<cv::Mat>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].data != b[i].data || a[i].size() != b[i].size() || a[i].type() != b[i].type())
      return false;
  return true;
}
}  // namespace

void GnmNavigatorModel::encode(const std::vector<cv::Mat>& context) {
  if (!obs_encoding_.empty() && sameImages(context, cached_context_)) return;
  cached_context_.clear();
  obs_encoding_.release();
  obs_blob_ = model_.observationBlob(context);
  obs_encoding_ = model_.encodeObservation(obs_blob_);
  cached_context_ = context;
  ++encoder_runs_;
}

std::vector<float> GnmNavigatorModel::distances(const std::vector<cv::Mat>& context,
                                                const std::vector<cv::Mat>& goals) {
  if (goals.empty()) return {};
  encode(context);
  std::vector<float> d;
  for (const auto& p : model_.predictFromBlobs(obs_blob_, obs_encoding_, goals))
    d.push_back(p.distance);
  return d;
}

std::vector<float> GnmNavigatorModel::embedding(const std::vector<cv::Mat>& context) {
  encode(context);
  return std::vector<float>(obs_encoding_.begin<float>(), obs_encoding_.end<float>());
}

GnmPrediction GnmNavigatorModel::predict(const std::vector<cv::Mat>& context, const cv::Mat& goal) {
  encode(context);
  return model_.predictFromBlobs(obs_blob_, obs_encoding_, {goal}).front();
}

}  // namespace gnm
