#include "app/mission_session.h"

#include "core/errors.h"
#include "mapping/world_start.h"
#include "robots/robot_catalog.h"
#include "robots/robot_factory.h"
#include "robots/sim/start_noise.h"
#include "robots/sim/world.h"

namespace gnm::app {
namespace {

// Puts the simulated robot down at sim.start, or else near the map's teach start (the simulator
// harness reads that pose from the map; the navigator never sees it). Returns the node the robot
// starts at, when it is known.
std::optional<NodeId> placeSimRobot(LoadedMission& l, bool realtime) {
  const Mission& m = l.mission;
  l.sim.world = sim::World::loadShared(m.world);
  l.sim.seed = m.seed;
  l.sim.realtime = realtime;
  if (m.start) {
    l.sim.start = m.start;
    try {
      l.sim_robot = makeRobot(l.robot, &l.sim);
    } catch (const InputError& e) {
      throw ConfigError(m.file, m.start_line, "sim.start", e.what());
    }
    return std::nullopt;
  }
  const TeachStart teach = teachStart(l.setup->store(), l.setup->map());
  if (!teach.pose)
    throw ConfigError(m.file, m.world_line, "sim",
                      "expected sim.start: [x, y, yaw]: the map " + m.map +
                          " does not keep where its first node (node " +
                          std::to_string(teach.node) + ", traversal " +
                          std::to_string(teach.traversal) +
                          ") was in the world (recorded before gnm kept it, imported, or not in "
                          "the simulator)");
  sim::Rng rng(m.seed);
  try {
    l.sim_robot = sim::makeRobotNear(l.robot, l.sim, *teach.pose, sim::StartNoise{}, rng);
  } catch (const InputError& e) {
    throw ConfigError(m.file, m.world_line, "sim",
                      "the map's teach start (node " + std::to_string(teach.node) +
                          ") is not a free pose in " + m.world + ": " + e.what());
  }
  return teach.node;
}

}  // namespace

LoadedMission loadMission(const std::string& path, bool realtime) {
  LoadedMission l;
  l.mission = Mission::load(path);
  const Mission& m = l.mission;
  auto at = [&](int line, const char* key, auto&& f) {
    try {
      return f();
    } catch (const ConfigError&) {
      throw;
    } catch (const InputError& e) {
      throw ConfigError(m.file, line, key, e.what());
    }
  };
  l.robot = at(m.robot_line, "robot", [&] { return RobotCatalog().load(m.robot); });
  if (!m.world.empty())
    at(m.world_line, "sim.world", [&] { return sim::World::loadShared(m.world); });
  l.setup = at(m.map_line, "map",
               [&] { return std::make_unique<NavigatorSetup>(m.map, m.model, l.robot); });
  validateMission(m, *l.setup);
  if (!m.world.empty()) l.start_node = placeSimRobot(l, realtime);
  checkMissionRoutes(m, *l.setup, l.start_node);
  return l;
}

}  // namespace gnm::app
