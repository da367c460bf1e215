#include "policy/navigator_setup.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "robots/controllers/make_controller.h"

namespace gnm {
namespace {
cv::Mat readImage(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such goal image");
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty()) throw InputError(path + ": not an image OpenCV can read");
  return img;
}
}  // namespace

const char* GoalSpec::kindName(Kind k) {
  switch (k) {
    case Kind::kNode:
      return "node";
    case Kind::kName:
      return "name";
    case Kind::kImage:
      return "image";
  }
  return "?";
}

NavigatorSetup::NavigatorSetup(const std::string& map_dir, const std::string& model_path,
                               const RobotConfig& robot, NavigatorOptions options)
    : store_(MapStore::open(map_dir, MapStore::Access::kRead)), map_(store_.load()) {
  if (map_.nodeCount() == 0) throw InputError(map_dir + ": the map has no nodes");
  if (model_path.empty()) throw InputError("--model: give a model bundle (NAME.yaml)");
  owned_gnm_ = GnmModel::load(model_path);
  gnm_ = owned_gnm_.get();
  build(robot, options);
}

NavigatorSetup::NavigatorSetup(const std::string& map_dir, GnmModel& model,
                               const RobotConfig& robot, NavigatorOptions options)
    : store_(MapStore::open(map_dir, MapStore::Access::kRead)), map_(store_.load()), gnm_(&model) {
  if (map_.nodeCount() == 0) throw InputError(map_dir + ": the map has no nodes");
  build(robot, options);
}

void NavigatorSetup::build(const RobotConfig& robot, const NavigatorOptions& options) {
  controller_ = makeWaypointController(robot);
  images_ = std::make_unique<NodeImages>(store_.dir());
  model_ = std::make_unique<GnmNavigatorModel>(*gnm_);
  embeddings_ = std::make_unique<NodeEmbeddings>(*model_, map_, *images_);
  embeddings_->preload(store_.loadEmbeddings(gnm_->name()));
  // Missing ones now, so that relocalising never computes a whole map's inside a step.
  embeddings_->computeAll();
  navigator_ = std::make_unique<Navigator>(map_, *images_, *model_, *embeddings_, *controller_,
                                           robot, options);
}

void NavigatorSetup::checkGoal(const GoalSpec& goal) const {
  switch (goal.kind) {
    case GoalSpec::Kind::kNode:
    case GoalSpec::Kind::kName: {
      const auto id = map_.findByName(goal.value);
      if (goal.kind == GoalSpec::Kind::kName) {
        if (!id)
          throw InputError(store_.dir().string() + ": no node is named '" + goal.value + "'");
        return;
      }
      if (goal.value.empty() || goal.value.find_first_not_of("0123456789") != std::string::npos)
        throw InputError("node '" + goal.value + "': expected a node id (a whole number)");
      map_.node(std::stoll(goal.value));
      return;
    }
    case GoalSpec::Kind::kImage:
      readImage(goal.value);
      return;
  }
}

ResolvedGoal NavigatorSetup::setGoal(const GoalSpec& goal) {
  checkGoal(goal);
  ResolvedGoal r;
  navigator_->reset();
  if (goal.kind == GoalSpec::Kind::kImage) {
    const GoalVouch v = navigator_->setGoalImage(readImage(goal.value));
    r.node = v.node;
    r.image_distance = v.distance;
    r.describe = "image " + goal.value + " (" + v.explain(map_) + ")";
    return r;
  }
  r.node =
      goal.kind == GoalSpec::Kind::kName ? *map_.findByName(goal.value) : map_.resolve(goal.value);
  navigator_->setGoal(r.node);
  const std::string& name = map_.node(r.node).name;
  r.describe = "node " + std::to_string(r.node) + (name.empty() ? "" : " '" + name + "'");
  return r;
}

}  // namespace gnm
