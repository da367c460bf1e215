#include "cli/command_options.h"

namespace gnm::cli {

CLI::App* addCommandGroup(CLI::App& app, const std::string& name, const std::string& help) {
  CLI::App* group = app.add_subcommand(name, help);
  group->require_subcommand(1);
  return group;
}

void addRobotOptions(CLI::App* cmd, RobotOptions& o) {
  cmd->add_option("--robot", o.robot, "Robot name or YAML file")->required();
  cmd->add_option("--sim", o.world,
                  "Drive the simulator in this world (.ot or .bt) instead of the robot's driver");
  cmd->add_option("--start", o.start,
                  "Simulator start pose x,y,yaw (default: a scripted path's start, else a free "
                  "pose)");
  cmd->add_option("--seed", o.seed, "Simulator seed (odometry drift, dropped frames, image noise)")
      ->capture_default_str();
  cmd->add_flag("--realtime", o.realtime,
                "Pace the simulator to the wall clock (always on for keyboard and joystick)");
}

CLI::Option* addWorldOption(CLI::App* cmd, std::string& world) {
  return cmd->add_option("--world", world, "World file (.ot or .bt)")->required();
}

CLI::Option* addModelOption(CLI::App* cmd, std::string& model, const std::string& help) {
  return cmd->add_option("--model", model, help);
}

CLI::Option* addJsonFlag(CLI::App* cmd, bool& json, const std::string& help) {
  return cmd->add_flag("--json", json, help);
}

}  // namespace gnm::cli
