#include "robots/sim/occupancy_map.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <queue>

namespace gnm::sim {

BodyBand bodyBand(const RobotConfig& robot) {
  return {kGroundClearance, std::max(kMinBodyHeight, robot.camera.mount_height + kBodyAboveCamera)};
}

OccupancyMap::OccupancyMap(const World& world, const BodyBand& band)
    : res_(world.resolution()), band_(band) {
  const VoxelGrid& g = world.solid();
  origin_x_ = g.minIndex().x() * res_;
  origin_y_ = g.minIndex().y() * res_;
  const int w = g.size().x(), h = g.size().y();
  // Voxel k is in the band when its centre is.
  const int k0 = static_cast<int>(std::ceil(band.z_lo / res_ - 0.5));
  const int k1 = static_cast<int>(std::floor(band.z_hi / res_ - 0.5));
  blocked_ = cv::Mat::zeros(h, w, CV_8U);
  for (int cy = 0; cy < h; ++cy)
    for (int cx = 0; cx < w; ++cx)
      if (g.anyInColumn(g.minIndex().x() + cx, g.minIndex().y() + cy, k0, k1))
        blocked_.at<std::uint8_t>(cy, cx) = 1;
  // Free = 255 inside a border of obstacle (the world's edge), then distance to the nearest 0.
  cv::Mat free(h + 2, w + 2, CV_8U, cv::Scalar(0));
  cv::Mat inner = free(cv::Rect(1, 1, w, h));
  inner.setTo(255);
  inner.setTo(0, blocked_);
  cv::Mat dist;
  cv::distanceTransform(free, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  // Centre-to-centre distance minus half a cell: the distance to the obstacle column's near side.
  clearance_ = dist(cv::Rect(1, 1, w, h)).clone();
  clearance_ = clearance_ * res_ - 0.5 * res_;
  cv::max(clearance_, 0.0, clearance_);
  clearance_.setTo(0.0f, blocked_);
  double mx = 0;
  cv::minMaxLoc(clearance_, nullptr, &mx);
  max_clearance_ = mx;
}

bool OccupancyMap::inside(double x, double y) const {
  return x >= origin_x_ && y >= origin_y_ && x < origin_x_ + width() * res_ &&
         y < origin_y_ + height() * res_;
}

Eigen::Vector2i OccupancyMap::cellOf(double x, double y) const {
  if (!inside(x, y)) return {-1, -1};
  return {std::min(width() - 1, static_cast<int>((x - origin_x_) / res_)),
          std::min(height() - 1, static_cast<int>((y - origin_y_) / res_))};
}

Eigen::Vector2d OccupancyMap::centreOf(const Eigen::Vector2i& c) const {
  return {origin_x_ + (c.x() + 0.5) * res_, origin_y_ + (c.y() + 0.5) * res_};
}

double OccupancyMap::clearance(double x, double y) const {
  const Eigen::Vector2i c = cellOf(x, y);
  if (c.x() < 0) return 0.0;
  return clearance_.at<float>(c.y(), c.x());
}

double OccupancyMap::freeRun(double x, double y, double yaw, double radius, double max_dist) const {
  const double step = res_;
  double d = 0;
  while (d + step <= max_dist) {
    if (!discFree(x + (d + step) * std::cos(yaw), y + (d + step) * std::sin(yaw), radius)) break;
    d += step;
  }
  return d;
}

std::optional<Pose2> OccupancyMap::freeStartPose(double radius, double margin) const {
  const Eigen::Vector2d centre(origin_x_ + width() * res_ / 2, origin_y_ + height() * res_ / 2);
  for (double need : {radius + margin, radius}) {
    double best = 1e300;
    Eigen::Vector2i best_cell(-1, -1);
    for (int cy = 0; cy < height(); ++cy)
      for (int cx = 0; cx < width(); ++cx) {
        if (clearance_.at<float>(cy, cx) < need) continue;
        const double d = (centreOf({cx, cy}) - centre).squaredNorm();
        if (d < best) {
          best = d;
          best_cell = {cx, cy};
        }
      }
    if (best_cell.x() < 0) continue;
    const Eigen::Vector2d p = centreOf(best_cell);
    constexpr int kDirections = 16;
    double best_yaw = 0, best_run = -1;
    for (int a = 0; a < kDirections; ++a) {
      const double yaw = 2 * std::numbers::pi * a / kDirections;
      const double run = freeRun(p.x(), p.y(), yaw, radius, 20.0);
      if (run > best_run + 1e-9) {
        best_run = run;
        best_yaw = yaw;
      }
    }
    return Pose2(p.x(), p.y(), best_yaw);
  }
  return std::nullopt;
}

cv::Mat OccupancyMap::geodesicFrom(const Eigen::Vector2i& start, double radius) const {
  cv::Mat dist(height(), width(), CV_32F, cv::Scalar(-1.0f));
  if (start.x() < 0 || start.y() < 0 || start.x() >= width() || start.y() >= height() ||
      clearance_.at<float>(start.y(), start.x()) < radius)
    return dist;
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  std::vector<float> best(static_cast<std::size_t>(width()) * height(), 1e30f);
  const int s = start.y() * width() + start.x();
  best[s] = 0;
  open.push({0.0f, s});
  const float diag = static_cast<float>(res_ * std::numbers::sqrt2);
  const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (!open.empty()) {
    const auto [d, n] = open.top();
    open.pop();
    if (d > best[n]) continue;
    const int cx = n % width(), cy = n / width();
    dist.at<float>(cy, cx) = d;
    for (int e = 0; e < 8; ++e) {
      const int nx = cx + dx[e], ny = cy + dy[e];
      if (nx < 0 || ny < 0 || nx >= width() || ny >= height()) continue;
      if (clearance_.at<float>(ny, nx) < radius) continue;
      const float nd = d + (e < 4 ? static_cast<float>(res_) : diag);
      const int m = ny * width() + nx;
      if (nd < best[m]) {
        best[m] = nd;
        open.push({nd, m});
      }
    }
  }
  return dist;
}

}  // namespace gnm::sim
