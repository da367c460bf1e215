#pragma once

#include <cstddef>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "core/context_buffer.h"
#include "core/frame.h"
#include "mapping/localizer.h"
#include "mapping/node_embeddings.h"
#include "mapping/node_images.h"
#include "mapping/planner.h"
#include "mapping/topo_map.h"
#include "policy/navigator_model.h"
#include "robots/controllers/waypoint_controller.h"
#include "robots/robot.h"
#include "robots/robot_config.h"

namespace gnm {

struct NavigatorOptions {
  LocalizerOptions localizer;
  // The authors' close_threshold (model steps): a subgoal this near is passed for the next one.
  double close_threshold = 3.0;
  // Reached: localised at the goal node (or, for an image goal, predicted to be this near the
  // goal image) with the predicted distance under this many steps.
  double goal_threshold = 3.0;
};

// What one navigation step decided. The navigator computes; its caller (runNavigation) sends.
struct NavigatorStep {
  bool ready = false;  // the context buffer was full; nothing else is set when it was not
  Localization localization;
  std::optional<NodeId> subgoal;  // the node steered toward (nullopt: the goal image itself)
  double subgoal_distance = 0.0;  // predicted steps to the subgoal (or goal image)
  std::vector<NormalisedWaypoint> waypoints;
  VelocityCommand command;  // the controller's, zero when reached, lost or without a path
  bool reached = false;
  bool lost = false;          // the localiser found no node under its relocalise threshold
  bool no_path = false;       // the estimate cannot reach the goal in the map
  bool replanned = false;     // a new path was planned this step
  std::size_t remaining = 0;  // nodes left on the path after the estimate
};

// The closed loop's brain, one step per camera frame at the robot's frame_rate: the frame goes
// into a ContextBuffer (the model's context, spaced 1 / frame_rate); the Localizer (window along
// the path + global relocalisation) says which node the robot is at; Dijkstra (Planner) plans
// from there to the goal when the estimate leaves the path; the subgoal is the estimate, or the
// next node on the path once the estimate is nearer than close_threshold (and once more when the
// model says the subgoal itself is that near); the model's waypoints toward the subgoal's image
// go to the robot's WaypointController. It sees frames and odometry only, never the simulator.
//
// The goal is a node, or an image: the image is localised in the map first (the node from which
// it is predicted nearest); on arriving at that node the navigator steers toward the image
// itself until it is predicted under goal_threshold.
class Navigator {
 public:
  Navigator(const TopoMap& map, NodeImages& images, NavigatorModel& model,
            NodeEmbeddings& embeddings, const WaypointController& controller,
            const RobotConfig& robot, NavigatorOptions options = {});

  void setGoal(NodeId goal);
  // Localises the image in the map and makes the node it is nearest from the goal.
  GoalMatch setGoalImage(const cv::Mat& image);
  NodeId goal() const { return goal_; }
  bool hasGoalImage() const { return !goal_image_.empty(); }
  const std::vector<NodeId>& path() const { return path_; }

  // Forgets the context and the estimate (after the robot was moved, or before a new goal).
  void reset();
  NavigatorStep step(const Frame& frame);

  Localizer& localizer() { return localizer_; }
  const NavigatorOptions& options() const { return options_; }

 private:
  static void checkPrediction(const GnmPrediction& p);
  std::vector<NormalisedWaypoint> toWaypoints(const GnmPrediction& p) const;

  const TopoMap& map_;
  NodeImages& images_;
  NavigatorModel& model_;
  const WaypointController& controller_;
  RobotConfig robot_;
  NavigatorOptions options_;
  Localizer localizer_;
  Planner planner_;
  ContextBuffer buffer_;
  NodeId goal_ = -1;
  cv::Mat goal_image_;
  std::vector<NodeId> path_;
};

}  // namespace gnm
