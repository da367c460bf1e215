#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "core/context_buffer.h"
#include "core/frame.h"
#include "core/pose.h"
#include "mapping/distance_model.h"
#include "mapping/map_store.h"

namespace gnm {

struct RecorderOptions {
  // A node every dt seconds of the robot's clock (the authors' way); unset: none by time.
  std::optional<double> dt = 1.0;
  // With a model: a node as soon as the predicted distance from the last node to the current
  // frame exceeds max_gap steps.
  std::optional<double> max_gap;
  // Where the robot starts in a simulated world (the harness knows it; a robot does not):
  // stored with the traversal (mapping/world_start.h), so a simulated mission can start where
  // this traversal did. Unset on hardware.
  std::optional<Pose2> world_start;
};

struct RecordStatus {
  int traversal = -1;
  std::size_t nodes = 0;   // nodes written in this traversal
  std::size_t frames = 0;  // frames seen
  double elapsed = 0.0;    // seconds of robot clock since the first frame
  double gap = 0.0;        // since the last node: predicted steps (model) or seconds (no model)
  std::optional<NodeId> last_node;
};

// Turns a stream of frames into a new traversal of a map: a node whenever dt seconds have passed
// or the model's predicted distance from the last node exceeds max_gap, and a temporal edge from
// each node to the next whose distance is the model's prediction when a model is given, else the
// elapsed steps at the robot's frame rate ((t1 - t0) * frame_rate). Every node is one transaction
// (see MapStore), so a reader sees the traversal grow and a killed process loses at most the
// frame in flight.
//
// It keeps a ContextBuffer of the model's contextLength() frames spaced one frame period apart:
// the context at a node is what the "from" side of the gap is scored with. The robot loop that
// feeds it (frames from a Robot, commands from a TeleopSource) lives with the caller, since
// mapping/ does not know robots.
class Recorder {
 public:
  Recorder(MapStore& store, std::string robot_name, double frame_rate, RecorderOptions options,
           DistanceModel* model = nullptr);

  // Considers one frame; true when it became a node.
  bool addFrame(const Frame& frame);
  // Makes the last frame seen a node when it is not one (the end of a traversal is often where
  // a goal will be). Safe to call more than once.
  void finish();
  const RecordStatus& status() const { return status_; }

 private:
  std::vector<cv::Mat> currentContext() const;
  void writeNode(const Frame& frame, std::optional<double> model_distance);

  MapStore& store_;
  std::string robot_name_;
  double frame_rate_;
  RecorderOptions options_;
  DistanceModel* model_;
  ContextBuffer buffer_;
  std::deque<Frame> recent_;  // the newest frames, to pad a context the buffer cannot fill yet
  std::optional<Frame> last_frame_;
  bool last_frame_is_node_ = false;
  std::optional<double> last_gap_;  // model distance of the last frame from the last node
  double last_node_time_ = 0.0;
  double first_time_ = 0.0;
  std::vector<cv::Mat> node_context_;
  RecordStatus status_;
};

}  // namespace gnm
