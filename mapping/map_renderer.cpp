#include "mapping/map_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>

#include "mapping/link_poses.h"

namespace gnm {
namespace {

constexpr int kMargin = 60;
constexpr int kBarHeight = 50;
const cv::Scalar kBackground(250, 250, 250);
const cv::Scalar kInk(40, 40, 40);

// Distinct traversal colours (BGR).
const cv::Scalar kTraversalColours[] = {{200, 90, 30},  {40, 140, 230}, {60, 170, 60},
                                        {170, 60, 170}, {30, 60, 200},  {150, 150, 20}};

cv::Scalar distanceColour(double d, double max_d) {
  const double t = max_d > 0 ? std::clamp(d / max_d, 0.0, 1.0) : 0.0;
  cv::Mat one(1, 1, CV_8UC1, cv::Scalar(static_cast<int>(std::lround(t * 255))));
  cv::Mat rgb;
  cv::applyColorMap(one, rgb, cv::COLORMAP_VIRIDIS);
  const cv::Vec3b c = rgb.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

}  // namespace

cv::Mat renderMap(const TopoMap& map, NodeImages& images, const MapRenderOptions& options) {
  // World positions: odometry (traversals joined by posed links drawn in one frame), or a row
  // per traversal for nodes without it.
  std::map<NodeId, cv::Point2d> world;
  double row_spacing = 1.0;
  const std::map<int, Pose2> aligned = traversalAlignment(map);
  for (int t : map.traversals()) {
    const auto order = map.traversalNodes(t);
    const auto frame = aligned.find(t);
    for (std::size_t i = 0; i < order.size(); ++i) {
      const MapNode& n = map.node(order[i]);
      if (n.odometry) {
        const Pose2 p = frame == aligned.end() ? *n.odometry : frame->second * *n.odometry;
        world[n.id] = cv::Point2d(p.x(), p.y());
      } else {
        world[n.id] = cv::Point2d(static_cast<double>(i), -row_spacing * 3 * t);
      }
    }
  }
  double min_x = 0, max_x = 1, min_y = 0, max_y = 1;
  if (!world.empty()) {
    min_x = min_y = std::numeric_limits<double>::infinity();
    max_x = max_y = -std::numeric_limits<double>::infinity();
    for (const auto& [id, p] : world) {
      min_x = std::min(min_x, p.x);
      max_x = std::max(max_x, p.x);
      min_y = std::min(min_y, p.y);
      max_y = std::max(max_y, p.y);
    }
  }
  const double span_x = std::max(max_x - min_x, 1.0), span_y = std::max(max_y - min_y, 1.0);
  const int width = std::max(options.width, 320);
  const int inner_w = width - 2 * kMargin;
  const double scale = inner_w / std::max(span_x, span_y * 0.5);
  const int inner_h = std::max(200, static_cast<int>(std::ceil(span_y * scale)));
  const int height = inner_h + 2 * kMargin + kBarHeight;
  cv::Mat canvas(height, width, CV_8UC3, kBackground);
  auto px = [&](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(kMargin + (p.x - min_x) * scale),
                     static_cast<int>(kMargin + inner_h - (p.y - min_y) * scale));
  };

  double max_d = 0;
  for (const auto& [key, e] : map.edges()) max_d = std::max(max_d, e.distance);
  if (max_d <= 0) max_d = 1;

  // Thumbnails first (underneath everything else).
  if (options.thumbnail > 0 && map.nodeCount() > 0) {
    const std::size_t every =
        std::max<std::size_t>(1, map.nodeCount() / std::max(1, options.max_thumbnails));
    int slot = 0;
    for (int t : map.traversals()) {
      const auto order = map.traversalNodes(t);
      for (std::size_t i = 0; i < order.size(); i += every) {
        const MapNode& n = map.node(order[i]);
        cv::Mat img;
        try {
          img = images.get(n);
        } catch (const std::exception&) {
          continue;  // a missing image is reported by `map check`, not drawn
        }
        const int tw = options.thumbnail;
        const int th = std::max(1, tw * img.rows / std::max(1, img.cols));
        cv::Mat thumb;
        cv::resize(img, thumb, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
        const cv::Point at = px(world[n.id]);
        const int dx = (slot % 2 ? 1 : -1) * (tw / 2 + 14),
                  dy = (slot / 2 % 2 ? 1 : -1) * (th / 2 + 14);
        ++slot;
        cv::Rect r(at.x + dx - tw / 2, at.y + dy - th / 2, tw, th);
        r &= cv::Rect(0, 0, width, height - kBarHeight);
        if (r.width <= 0 || r.height <= 0) continue;
        cv::line(canvas, at, cv::Point(r.x + r.width / 2, r.y + r.height / 2),
                 cv::Scalar(180, 180, 180), 1, cv::LINE_AA);
        thumb(cv::Rect(r.x - (at.x + dx - tw / 2), r.y - (at.y + dy - th / 2), r.width, r.height))
            .copyTo(canvas(r));
        cv::rectangle(canvas, r, cv::Scalar(120, 120, 120), 1);
      }
    }
  }

  // Edges, coloured by distance, with an arrowhead toward `to`.
  for (const auto& [key, e] : map.edges()) {
    const cv::Point a = px(world[e.from]), b = px(world[e.to]);
    const int thickness = e.kind == EdgeKind::kTemporal ? 1 : 2;
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const double tip = len > 0 ? std::min(0.3, 10.0 / len) : 0.0;
    cv::arrowedLine(canvas, a, b, distanceColour(e.distance, max_d), thickness, cv::LINE_AA, 0,
                    tip);
  }
  // Nodes and names.
  for (const auto& [id, n] : map.nodes()) {
    const cv::Point p = px(world[id]);
    const cv::Scalar colour =
        kTraversalColours[static_cast<std::size_t>(std::max(0, n.traversal)) %
                          (sizeof kTraversalColours / sizeof kTraversalColours[0])];
    cv::circle(canvas, p, n.name.empty() ? 3 : 5, colour, cv::FILLED, cv::LINE_AA);
    if (!n.name.empty())
      cv::putText(canvas, n.name, p + cv::Point(7, -7), cv::FONT_HERSHEY_SIMPLEX, 0.45, kInk, 1,
                  cv::LINE_AA);
  }
  // Colour bar: predicted distance.
  const int bar_y = height - kBarHeight + 10, bar_w = std::min(400, width - 2 * kMargin);
  for (int i = 0; i < bar_w; ++i)
    cv::line(canvas, cv::Point(kMargin + i, bar_y), cv::Point(kMargin + i, bar_y + 12),
             distanceColour(max_d * i / std::max(1, bar_w - 1), max_d));
  char label[96];
  std::snprintf(label, sizeof label, "edge distance 0 .. %.1f steps   %zu nodes, %zu edges", max_d,
                map.nodeCount(), map.edgeCount());
  cv::putText(canvas, label, cv::Point(kMargin, bar_y + 30), cv::FONT_HERSHEY_SIMPLEX, 0.45, kInk,
              1, cv::LINE_AA);
  return canvas;
}

}  // namespace gnm
