#include "mapping/recorder.h"

#include <stdexcept>

#include "core/errors.h"
#include "mapping/world_start.h"

namespace gnm {
namespace {

// Node times are compared with this slack so that dt = 1 s at 4 Hz gives a node every 4 frames
// despite floating-point stamps.
constexpr double kTimeSlack = 1e-6;

}  // namespace

Recorder::Recorder(MapStore& store, std::string robot_name, double frame_rate,
                   RecorderOptions options, DistanceModel* model)
    : store_(store),
      robot_name_(std::move(robot_name)),
      frame_rate_(frame_rate),
      options_(options),
      model_(model),
      buffer_(model ? model->contextLength() - 1 : 0, 1.0 / (frame_rate > 0 ? frame_rate : 1.0)) {
  if (!(frame_rate > 0)) throw InputError("recording needs a frame_rate > 0");
  if (options_.dt && !(*options_.dt > 0)) throw InputError("--dt: expected a number > 0 seconds");
  if (options_.max_gap && !model_) throw InputError("--max-gap needs --model");
  if (options_.max_gap && !(*options_.max_gap > 0))
    throw InputError("--max-gap: expected a number > 0 steps");
  if (!options_.dt && !options_.max_gap)
    throw InputError("recording needs --dt or --model with --max-gap");
  store_.requireWritable();
}

std::vector<cv::Mat> Recorder::currentContext() const {
  const int length = model_ ? model_->contextLength() : 1;
  std::vector<cv::Mat> out;
  if (auto ctx = buffer_.context()) {
    for (const Frame& f : *ctx) out.push_back(f.image);
    return out;
  }
  // Not enough history yet: the newest frames, padded with the oldest of them.
  for (const Frame& f : recent_) out.push_back(f.image);
  while (static_cast<int>(out.size()) < length) out.insert(out.begin(), out.front());
  if (static_cast<int>(out.size()) > length) out.erase(out.begin(), out.end() - length);
  return out;
}

bool Recorder::addFrame(const Frame& frame) {
  if (frame.image.empty()) throw std::runtime_error("the robot delivered an empty frame");
  buffer_.push(frame);
  recent_.push_back(frame);
  const std::size_t keep = model_ ? static_cast<std::size_t>(model_->contextLength()) : 1;
  while (recent_.size() > keep) recent_.pop_front();
  if (status_.frames == 0) first_time_ = frame.stamp;
  ++status_.frames;
  status_.elapsed = frame.stamp - first_time_;
  last_frame_ = frame;
  last_frame_is_node_ = false;

  if (!status_.last_node) {
    writeNode(frame, std::nullopt);
    return true;
  }
  bool take = false;
  last_gap_.reset();
  if (options_.max_gap) {
    // The gap decides: score the frame from the last node's context, every frame. (With dt
    // alone a model scores only the edge, once per node, in writeNode().)
    const auto d = model_->distances(node_context_, {frame.image});
    if (d.size() != 1)
      throw std::runtime_error("model " + model_->name() + " returned no distance");
    last_gap_ = d[0];
    status_.gap = d[0];
    if (d[0] > *options_.max_gap) take = true;
  }
  if (!options_.max_gap) status_.gap = frame.stamp - last_node_time_;
  if (options_.dt && frame.stamp - last_node_time_ >= *options_.dt - kTimeSlack) take = true;
  if (!take) return false;
  writeNode(frame, last_gap_);
  return true;
}

void Recorder::finish() {
  if (last_frame_ && !last_frame_is_node_) writeNode(*last_frame_, last_gap_);
}

void Recorder::writeNode(const Frame& frame, std::optional<double> model_distance) {
  if (status_.traversal < 0) {
    status_.traversal = store_.beginTraversal(robot_name_, "record");
    if (options_.world_start) saveWorldStart(store_, status_.traversal, *options_.world_start);
  }
  std::optional<MapEdge> edge;
  if (status_.last_node) {
    MapEdge e;
    e.from = *status_.last_node;  // e.to: the id the store allocates
    e.kind = EdgeKind::kTemporal;
    if (model_ && !model_distance && !node_context_.empty()) {
      const auto d = model_->distances(node_context_, {frame.image});
      if (d.size() != 1)
        throw std::runtime_error("model " + model_->name() + " returned no distance");
      model_distance = d[0];
    }
    if (model_distance) {
      e.distance = std::max(0.0, *model_distance);
      e.model = model_->name();
    } else {
      e.distance = (frame.stamp - last_node_time_) * frame_rate_;
    }
    edge = e;
  }
  MapNode node;
  node.odometry = frame.odometry;
  node.time = frame.stamp;
  node.traversal = status_.traversal;
  node.id = store_.appendNode(node, frame.image, edge);
  ++status_.nodes;
  status_.last_node = node.id;
  status_.gap = 0.0;
  last_node_time_ = frame.stamp;
  last_frame_is_node_ = true;
  if (model_) node_context_ = currentContext();
}

}  // namespace gnm
