#pragma once

#include <cstddef>
#include <deque>
#include <numbers>
#include <opencv2/core.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "core/context_buffer.h"
#include "core/frame.h"
#include "mapping/localizer.h"
#include "mapping/node_embeddings.h"
#include "mapping/node_images.h"
#include "mapping/planner.h"
#include "mapping/topo_map.h"
#include "policy/goal_voucher.h"
#include "policy/navigator_model.h"
#include "policy/parallax_pose.h"
#include "policy/place_verifier.h"
#include "policy/stages/arrival_check.h"
#include "policy/stages/final_approach.h"
#include "policy/stages/progress_gate.h"
#include "policy/stages/start_search.h"
#include "policy/stages/step_limit.h"
#include "policy/stages/subgoal_selector.h"
#include "policy/stages/waypoint_blend.h"
#include "policy/taught_path.h"
#include "policy/view_check.h"
#include "policy/visual_bearing.h"
#include "robots/controllers/waypoint_controller.h"
#include "robots/robot.h"
#include "robots/robot_config.h"

namespace gnm {

// The navigator's options, flat as in its YAML file (examples/navigator/default.yaml); the
// defaults are the stages' own (policy/stages/), which the navigator builds from these.
struct NavigatorOptions {
  NavigatorOptions();
  LocalizerOptions localizer;
  // The authors' close_threshold (model steps): a subgoal this near is passed for the next one.
  double close_threshold = SubgoalSelectorOptions{}.close_threshold;
  // Near the goal: localised at the goal node (or, for an image goal, predicted to be this near
  // the goal image) with the predicted distance under this many steps. Near is not reached:
  // see arrival_evidence.
  double goal_threshold = ArrivalCheckOptions{}.goal_threshold;
  // Where a goal photo was taken in the map, and whether it is there at all (GoalVoucher).
  GoalVouchOptions goal_vouch;
  // Feature geometry between two views (ViewCheck): the goal photo against node images.
  ViewCheckOptions views;
  // The same for the current frame against the goal's image on arrival: a tighter scale, since
  // a photo is placed at the node whose view it shares, but reached only where it was taken
  // (log scale 0.15: about 0.5 m of scenery 3 m away).
  ViewCheckOptions arrival_views = ArrivalCheck::Options::tightened(views);
  // "Reached" needs evidence from the current frame against the goal's image (the photo, or
  // the goal node's image): the same view by ViewCheck, or, where either image has too little
  // texture to judge, the model's distance under goal_threshold. Being localised at the goal
  // node or at the taught path's end only starts the final approach. Off: the first of those
  // is reached (the authors' recipe).
  bool arrival_evidence = true;
  // Pass the chosen subgoal too when the model says it is already under close_threshold (one
  // step further along the path than the authors go).
  bool advance_on_subgoal_distance = SubgoalSelectorOptions{}.advance_when_near;
  // Steer toward the node this many places after the estimate on the path: the estimate is
  // where the robot is, the next node where it goes. 0 is the authors' rule (the estimate until
  // it is predicted under close_threshold, then the next).
  int subgoal_ahead = SubgoalSelectorOptions{}.ahead;
  // Temporal consistency from odometry (never ground truth): along the path, the estimate may
  // run ahead of where it last was by at most the odometry distance driven since plus this many
  // metres (path lengths from the nodes' recorded odometry, linked edges counting 0). The model
  // alone lets the estimate jump several nodes ahead, and a subgoal far ahead cuts corners into
  // door frames. 0 turns it off (the authors' recipe has nothing like it).
  double progress_slack = ProgressGateOptions{}.slack;
  // Turn the GNM's waypoints by the visual bearing to the subgoal image (VisualBearing: the
  // heading change that matched features imply), times this gain; 0 turns it off. A sim-trained
  // waypoint head can be nearly blind to the goal (it learns to continue the context's motion);
  // the bearing keeps the robot on the taught heading while the model sets the pace.
  double bearing_gain = WaypointBlendOptions{}.bearing_gain;
  // Blend of the waypoints: this share from the taught path (TaughtPathTracker: the recorded
  // odometry's shape and speed, replayed from the dead-reckoned pose), the rest from the GNM.
  // Where the path has no recorded odometry the GNM's waypoints are used alone. 0: GNM only.
  double taught_path_weight = WaypointBlendOptions{}.taught_path_weight;
  TaughtPathOptions taught;
  // A localiser estimate whose predicted distance is above this many steps is weak: the model
  // put even the best node far away (with gnm_sim, a nominal camera's median is 2.7 steps and
  // its 90th percentile 8; a moved camera's median 13.6), so the taught path leans on it less
  // and is never re-anchored by it. Feature-verified places are never weak.
  double weak_localisation_above = 10.0;
  // Fix the taught path's pose sideways (and its heading) from the nearest node's image and its
  // neighbour's (ParallaxPose: corners tracked into both and the current frame, triangulated over
  // the teach odometry's baseline). The median bearing alone cannot tell a sideways offset from
  // a turn, so a camera turned on its mount drives the robot off the taught line.
  bool parallax_fix = true;
  // At most this many metres per control period (0: no cap). The loop sees one frame a period;
  // a robot that moves farther than this between frames outruns its own localisation (a Jackal
  // at 2 m/s and 4 Hz moves 0.5 m a frame, past door frames before it has seen them).
  double max_step = StepLimitOptions{}.max_step;
  // At most this many radians per control period (0: no cap), for the same reason: turning
  // farther between frames leaves little of one view in the next.
  double max_turn_step = StepLimitOptions{}.max_turn_step;
  // A run starts where the robot was put, which the map has not confirmed: until the first
  // sideways fix against a map image, for at most this many metres, half max_step a period
  // (0: off). A start off the taught line is measured, and corrected, before it is driven far.
  double cautious_start = StepLimitOptions{}.cautious_start;  // m
  // A run whose first frame shares its view with no single place of the map (GoalVoucher, as a
  // goal photo would be placed) turns in place looking for one, for at most this many radians,
  // before it drives on the model's guess (StartSearch; 0: off). Robots that cannot turn in
  // place do not.
  double start_search_turn = StartSearchOptions{}.max_turn;
  // While the localiser is lost, keep driving the taught path on odometry alone for up to this
  // many metres since the last localised step (0: stop at once; the safety monitor counts the
  // lost steps after that). Bridges short dropouts: glare, a passer-by, a moved camera.
  double bridge_lost = 1.5;
  // When the window looked wrong and the whole map was searched, the nodes scored are checked by
  // feature matches against the current frame (PlaceVerifier): one with at least this many, and
  // 1.5 times the median candidate's, is taken over the model's pick, lost or not; 0: off.
  int verify_matches = 30;
  // A context slot takes the frame nearest its time within this many frame periods (see
  // ContextBuffer): 1.5 lets a dropped frame's neighbour stand in, so a camera that loses
  // frames still gets a step nearly every frame it delivers; 0.5 needs every frame.
  double context_slot_tolerance = 1.5;

  // The authors' deployment recipe (drive-any-robot navigate.py) as options, the baseline:
  // score the nodes from 4 behind to 4 ahead of the last estimate, the smallest predicted
  // distance wins at once (no hysteresis, no relocalisation: the caller sets the start node),
  // steer toward the estimate, or the next node once it is under close_threshold 3, and reached
  // as soon as the estimate is the goal node (goal_threshold infinite).
  static NavigatorOptions authors();
};

// One stage's decision at a step, in words, for the run log: why the robot did what it did.
struct StageDecision {
  std::string stage;  // localise, verify, gate, plan, taught, arrival, subgoal, approach, ...
  std::string decision;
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
  bool lost = false;     // the localiser found no node under its relocalise threshold
  bool no_path = false;  // the estimate cannot reach the goal in the map
  // rad, + left: the visual bearing measured (to the taught path's nearest node when tracking
  // it, else to the subgoal, whose waypoints it turned), when one was found
  std::optional<double> bearing;
  std::optional<Pose2> taught_pose;  // the taught path tracker's pose, when it tracked
  std::optional<Pose2> parallax;     // the robot from the reference node's pose, when fixed
  bool parallax_motion = false;      // that fix's structure came from the robot's own motion
  double mount_yaw = 0.0;            // rad, + left: the camera's estimated turn on its mount
  double taught_remaining = 0.0;     // metres along the taught path to its end, when tracked
  bool replanned = false;            // a new path was planned this step
  bool gated = false;     // the localiser's estimate ran ahead of odometry and was held back
  bool bridged = false;   // lost, but driving the taught path on odometry (bridge_lost)
  bool verified = false;  // feature matches overruled the model's place (verify_matches)
  // Near the goal (at the taught path's end, or localised at the goal), but the current frame
  // does not show the goal's image: not called reached; the approach goes on.
  bool unconfirmed_end = false;
  // On arrival, and at the unconfirmed end: what the current frame showed of the goal's image.
  std::string arrival;
  // The final approach drove its limit without the frame showing the goal: stop, not reached.
  bool approach_failed = false;
  std::size_t remaining = 0;  // nodes left on the path after the estimate
  double context_span = 0.0;  // s, the context's oldest frame to its newest
  std::vector<StageDecision> decisions;  // in the order the stages ran
  void decide(std::string stage, std::string decision) {
    decisions.push_back({std::move(stage), std::move(decision)});
  }
};

// The closed loop's brain, one step per camera frame at the robot's frame_rate, as named stages
// over one per-step record (NavigatorStep), each saying what it decided: localise (Localizer),
// verify (PlaceVerifier), gate (ProgressGate), plan (Planner), taught (TaughtPathTracker with
// ParallaxPose and VisualBearing), arrival (ArrivalCheck), subgoal, approach (FinalApproach),
// waypoints (WaypointBlend), limit (StepLimit). In more detail: the frame goes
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
  // Places the photo in the map (GoalVoucher) and makes its node the goal; GoalRefused when the
  // photo shows no place of the map, or two.
  GoalVouch setGoalImage(const cv::Mat& image);
  // Where the photo would be placed, without setting it.
  GoalVouch vouchGoalImage(const cv::Mat& image) { return voucher_.vouch(image); }
  NodeId goal() const { return goal_; }
  const TopoMap& map() const { return map_; }
  bool hasGoalImage() const { return !goal_image_.empty(); }
  const std::vector<NodeId>& path() const { return path_; }

  // Forgets the context and the estimate (after the robot was moved, or before a new goal).
  void reset();
  // Where the robot starts, when known (the authors' recipe starts at the map's first node).
  void setStartNode(NodeId node) { localizer_.setEstimate(node); }
  NavigatorStep step(const Frame& frame);

  Localizer& localizer() { return localizer_; }
  const NavigatorOptions& options() const { return options_; }

 private:
  static void checkPrediction(const GnmPrediction& p);
  std::vector<NormalisedWaypoint> toWaypoints(const GnmPrediction& p) const;
  void setPath(std::vector<NodeId> path);
  bool gate(Localization& loc);
  bool verifyPlace(const cv::Mat& frame, Localization& loc);
  // The path from `here` to the goal node, or where there is none to another node of the goal
  // photo's place (the cheapest, which then becomes the goal node); nullopt when none has one.
  std::optional<PlannedPath> planToGoal(NodeId here);
  // Stage "arrival": whether the current frame shows the goal's image (arrival_evidence); says
  // why in s.arrival. `model_distance`: the model's steps from the context to the goal's image,
  // when known.
  bool confirmArrival(const std::vector<cv::Mat>& context, NavigatorStep& s,
                      std::optional<double> model_distance);
  // The taught path's stage: the reference node's pose fixed by parallax, else its bearing.
  std::optional<TaughtPathStep> trackTaughtPath(std::size_t i, const Frame& frame,
                                                const std::vector<cv::Mat>& images,
                                                NavigatorStep& s);
  std::optional<ParallaxFix> parallaxFix(std::size_t reference, const Frame& frame, Pose2& robot);
  // The newest earlier frame far enough from `frame` for structure from the robot's motion.
  const Frame* motionPartner(const Frame& frame, const Pose2& mount) const;
  // rad from the goal node's heading to the photo's, when the photo was vouched for there.
  std::optional<double> photoTurn() const;

  const TopoMap& map_;
  NodeImages& images_;
  NavigatorModel& model_;
  const WaypointController& controller_;
  RobotConfig robot_;
  NavigatorOptions options_;
  Localizer localizer_;
  VisualBearing bearing_;
  ViewCheck views_;
  GoalVoucher voucher_;
  ParallaxPose parallax_;
  TaughtPathTracker tracker_;
  PlaceVerifier verifier_;
  Planner planner_;
  ContextBuffer buffer_;
  ProgressGate gate_;
  SubgoalSelector subgoals_;
  ArrivalCheck arrival_;
  FinalApproach approach_;
  WaypointBlend blend_;
  StepLimit limit_;
  StartSearch search_;
  NodeId goal_ = -1;
  cv::Mat goal_image_;
  // The nodes of the goal photo's place: a path may end at any, the cheapest is taken.
  std::vector<NodeId> goal_place_;
  std::vector<double> goal_place_turns_;  // rad, from each place node's heading to the photo's
  std::vector<NodeId> path_;
  double since_fix_ = 0;  // odometry metres since the last localised step
  std::optional<Pose2> last_odometry_;
  // The parallax landmarks of the last (reference, second view) node pair.
  std::optional<std::pair<std::pair<NodeId, NodeId>, ParallaxLandmarks>> landmarks_;
  std::deque<Frame> recent_;  // the last few frames, newest last, for fixes from motion
  // The camera's direction of travel so far: its turn on the mount, which stays.
  MotionEvidence motion_evidence_;
  // Something other than dead reckoning from a guess has placed the robot since the run began.
  bool place_confirmed_ = false;
  // For the cautious start: whether a sideways fix was taken this run, and metres driven.
  bool fixed_this_run_ = false;
  double driven_this_run_ = 0;
  bool looked_at_start_ = false;  // the first step's look for the goal in the frame was made
};

}  // namespace gnm
