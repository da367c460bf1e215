#include "app/goal_navigation.h"

#include <filesystem>

#include "app/run_folder.h"
#include "app/run_status.h"
#include "robots/robot_catalog.h"
#include "robots/sim/ground_truth.h"

namespace gnm::app {
namespace fs = std::filesystem;

GoalNavigation::GoalNavigation(const GoalNavigationRequest& request) : request_(request) {
  checkRobotFlags(request.flags);  // before the map and the model load
  robot_ = RobotCatalog().load(request.robot);
  setup_ = std::make_unique<NavigatorSetup>(request.map, request.model, robot_, request.navigator);
  setup_->checkGoal(request.goal);
  opened_ = openRobot(robot_, request.flags);
  goal_ = setup_->setGoal(request.goal);
  RunLogMeta meta =
      navigationLogMeta(robot_, fs::absolute(request.map).string(),
                        fs::absolute(request.model).string(), request.goal, goal_.node);
  meta.frames = request.log_frames;
  if (opened_.simulated()) {
    meta.world = fs::absolute(request.flags.world).string();
    meta.sim_start = opened_.sim->start;
  }
  log_dir_ = request.log_dir.empty() ? newRunFolderName("navigate") : request.log_dir;
  log_ = std::make_unique<RunLog>(log_dir_, meta);
}

NavigationResult GoalNavigation::run(NavigationRunOptions options) {
  options.safety = request_.safety;
  options.log_frames = request_.log_frames;
  Robot& robot = *opened_.robot;
  if (const GroundTruth* gt = groundTruthOf(robot))  // scoring and drawing only
    options.annotate = [gt](RunLogStep& s) { s.true_pose = gt->truePose(); };
  try {
    robot.start();
  } catch (const std::exception& e) {
    log_->finish("failed", e.what(), 0);
    throw;
  }
  return runNavigation(robot, setup_->navigator(), options, log_.get());
}

}  // namespace gnm::app
