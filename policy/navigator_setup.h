#pragma once

#include <memory>
#include <string>

#include "mapping/map_store.h"
#include "mapping/node_embeddings.h"
#include "mapping/node_images.h"
#include "mapping/topo_map.h"
#include "policy/gnm_model.h"
#include "policy/navigator.h"
#include "policy/navigator_model.h"
#include "robots/controllers/waypoint_controller.h"
#include "robots/robot_config.h"

namespace gnm {

// A goal as people give it: a node id, a node name, or an image file.
struct GoalSpec {
  enum class Kind { kNode, kName, kImage };
  Kind kind = Kind::kNode;
  std::string value;
  static const char* kindName(Kind k);
};

struct ResolvedGoal {
  NodeId node = -1;
  double image_distance = 0;  // image goals: predicted steps from the node to the image
  std::string describe;       // "node 12", "node 12 'kitchen'", "image g.png (nearest node 12)"
};

// Everything a navigation run reads, opened once: the map (read-only), its images and cached
// embeddings, the model, the robot's controller and the Navigator over them. A mission reuses
// one for all its steps. Robots are made by the caller (the CLI), so this never knows whether
// the robot is simulated.
class NavigatorSetup {
 public:
  NavigatorSetup(const std::string& map_dir, const std::string& model_path,
                 const RobotConfig& robot, NavigatorOptions options = {});
  // The same over a model already loaded (an evaluation runs many maps with one model); `model`
  // must outlive this.
  NavigatorSetup(const std::string& map_dir, GnmModel& model, const RobotConfig& robot,
                 NavigatorOptions options = {});

  // Checks that the goal exists (node, name) or can be read (image) without changing anything;
  // InputError naming what was asked for.
  void checkGoal(const GoalSpec& goal) const;
  // Sets the navigator's goal (an image is localised in the map first) and resets its state.
  ResolvedGoal setGoal(const GoalSpec& goal);

  MapStore& store() { return store_; }
  const TopoMap& map() const { return map_; }
  GnmModel& gnm() { return *gnm_; }
  NodeEmbeddings& embeddings() { return *embeddings_; }
  Navigator& navigator() { return *navigator_; }
  const WaypointController& controller() const { return *controller_; }

 private:
  MapStore store_;
  TopoMap map_;
  std::unique_ptr<NodeImages> images_;
  void build(const RobotConfig& robot, const NavigatorOptions& options);

  std::unique_ptr<GnmModel> owned_gnm_;
  GnmModel* gnm_ = nullptr;
  std::unique_ptr<GnmNavigatorModel> model_;
  std::unique_ptr<NodeEmbeddings> embeddings_;
  std::unique_ptr<WaypointController> controller_;
  std::unique_ptr<Navigator> navigator_;
};

}  // namespace gnm
