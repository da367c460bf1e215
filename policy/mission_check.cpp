// Mission checks against the opened map: every goal resolves (validateMission) and every go
// step can be planned from where the robot will be (checkMissionRoutes). Apart from the parser
// (mission.cpp) because they need the navigator and the planner, which the parser does not.
#include <functional>
#include <map>

#include "core/config_node.h"
#include "core/errors.h"
#include "mapping/path_explanation.h"
#include "mapping/planner.h"
#include "policy/mission.h"
#include "policy/navigator_setup.h"

namespace gnm {

void validateMission(const Mission& mission, const NavigatorSetup& setup) {
  std::function<void(const std::vector<MissionStep>&)> walk =
      [&](const std::vector<MissionStep>& steps) {
        for (const auto& s : steps) {
          if (s.kind == MissionStep::Kind::kRepeat) walk(s.steps);
          if (s.kind != MissionStep::Kind::kGo) continue;
          try {
            setup.checkGoal(s.goal);
          } catch (const ConfigError&) {
            throw;
          } catch (const InputError& e) {
            throw ConfigError(mission.file, s.line,
                              s.label + ".go." + GoalSpec::kindName(s.goal.kind), e.what());
          }
        }
      };
  walk(mission.steps);
}

void checkMissionRoutes(const Mission& mission, NavigatorSetup& setup,
                        std::optional<NodeId> start) {
  const TopoMap& map = setup.map();
  const Planner planner(map);
  std::map<std::string, NodeId> placed;  // image goals, placed once each
  std::optional<NodeId> here = start;
  std::string where = "where the mission starts";
  std::function<void(const std::vector<MissionStep>&)> walk =
      [&](const std::vector<MissionStep>& steps) {
        for (const auto& s : steps) {
          // Two rounds of a repeat meet every pair of consecutive goals it has.
          if (s.kind == MissionStep::Kind::kRepeat)
            for (int i = 0; i < std::min(s.times, 2); ++i) walk(s.steps);
          if (s.kind != MissionStep::Kind::kGo) continue;
          const std::string key = s.label + ".go." + GoalSpec::kindName(s.goal.kind);
          NodeId goal = -1;
          try {
            if (s.goal.kind != GoalSpec::Kind::kImage) {
              goal = setup.setGoal(s.goal).node;
            } else if (auto it = placed.find(s.goal.value); it != placed.end()) {
              goal = it->second;
            } else {
              goal = placed[s.goal.value] = setup.setGoal(s.goal).node;
            }
          } catch (const ConfigError&) {
            throw;
          } catch (const InputError& e) {
            throw ConfigError(mission.file, s.line, key, e.what());
          }
          if (here && *here != goal && !planner.plan(*here, goal))
            throw ConfigError(mission.file, s.line, key,
                              explainNoPath(map, *here, goal) + " (node " + std::to_string(*here) +
                                  " is " + where + ")");
          here = goal;
          where = "the goal of " + s.label;
        }
      };
  walk(mission.steps);
}

}  // namespace gnm
