#include "robots/sim/top_view.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "robots/sim/color.h"

namespace gnm::sim {

TopView::TopView(const World& world, const Options& o) : bounds_(world.bounds()) {
  const VoxelGrid& g = world.solid();
  const double res = g.resolution();
  const double longest = std::max(bounds_.width(), bounds_.depth());
  scale_ =
      o.pixels_per_metre > 0 ? o.pixels_per_metre : std::max(1.0 / res, kDefaultSide / longest);
  if (longest * scale_ > kMaxSide) scale_ = kMaxSide / longest;
  const int w = std::max(1, static_cast<int>(std::round(bounds_.width() * scale_)));
  const int h = std::max(1, static_cast<int>(std::round(bounds_.depth() * scale_)));
  // One colour per voxel column first, then resized to the picture.
  cv::Mat cols(g.size().y(), g.size().x(), CV_8UC3);
  const int k_top = std::min(g.minIndex().z() + g.size().z() - 1,
                             static_cast<int>(std::floor(o.cut_height / res)) - 1);
  const double top_z = std::max(res, o.cut_height);
  for (int ly = 0; ly < g.size().y(); ++ly) {
    // Image row 0 is the world's north edge.
    cv::Vec3b* row = cols.ptr<cv::Vec3b>(g.size().y() - 1 - ly);
    for (int lx = 0; lx < g.size().x(); ++lx) {
      const int i = g.minIndex().x() + lx, j = g.minIndex().y() + ly;
      const int k = g.topInColumn(i, j, g.minIndex().z(), k_top);
      std::uint32_t c;
      if (k >= g.minIndex().z()) {
        const double z = (k + 0.5) * res;
        c = shade(g.get(i, j, k), 0.55 + 0.45 * std::min(1.0, z / top_z));
      } else {
        const std::uint32_t gc = world.groundAt(i, j);
        c = occupied(gc) ? shade(gc, 0.9) : rgb(40, 40, 40);
      }
      row[lx] = cv::Vec3b(blue(c), green(c), red(c));
    }
  }
  cv::resize(cols, image_, cv::Size(w, h), 0, 0,
             w >= cols.cols ? cv::INTER_NEAREST : cv::INTER_AREA);
}

cv::Point2f TopView::toPixel(double x, double y) const {
  return {static_cast<float>((x - bounds_.min_x) * scale_),
          static_cast<float>((bounds_.max_y - y) * scale_)};
}

void TopView::drawPath(const std::vector<Eigen::Vector2d>& pts, const cv::Scalar& bgr,
                       int thickness) {
  if (pts.empty()) return;
  std::vector<cv::Point> poly;
  constexpr int kShift = 4;  // sub-pixel precision for the polyline
  for (const auto& p : pts) {
    const cv::Point2f q = toPixel(p.x(), p.y());
    poly.emplace_back(static_cast<int>(q.x * (1 << kShift)), static_cast<int>(q.y * (1 << kShift)));
  }
  cv::polylines(image_, poly, false, bgr, thickness, cv::LINE_AA, kShift);
  cv::circle(image_, toPixel(pts.front().x(), pts.front().y()), thickness + 3,
             cv::Scalar(60, 200, 60), -1, cv::LINE_AA);
  cv::circle(image_, toPixel(pts.back().x(), pts.back().y()), thickness + 3,
             cv::Scalar(60, 60, 230), -1, cv::LINE_AA);
}

void TopView::drawPose(const Pose2& pose, double radius, const cv::Scalar& bgr) {
  const cv::Point2f c = toPixel(pose.x(), pose.y());
  const float r = static_cast<float>(std::max(2.0, radius * scale_));
  cv::circle(image_, c, static_cast<int>(r), bgr, 2, cv::LINE_AA);
  const cv::Point2f tip = toPixel(pose.x() + radius * 1.8 * std::cos(pose.yaw()),
                                  pose.y() + radius * 1.8 * std::sin(pose.yaw()));
  cv::line(image_, c, tip, bgr, 2, cv::LINE_AA);
}

}  // namespace gnm::sim
