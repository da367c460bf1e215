#include "robots/teleop/make_teleop.h"

#include "core/errors.h"

namespace gnm {

const TeleopRegistry& teleopRegistry() {
  static const TeleopRegistry registry = [] {
    TeleopRegistry r("teleop source");
    registerKeyboardTeleop(r);
    registerJoystickTeleop(r);
    registerPathTeleop(r);
    return r;
  }();
  return registry;
}

std::string teleopUsage() {
  std::string usage;
  const TeleopRegistry& sources = teleopRegistry();
  for (const std::string& name : sources.names())
    usage += (usage.empty() ? "" : " | ") + sources.find(name)->usage;
  return usage;
}

std::unique_ptr<TeleopSource> makeTeleop(const std::string& spec, Robot& robot) {
  const std::size_t colon = spec.find(':');
  const std::string name = spec.substr(0, colon);
  const bool has_colon = colon != std::string::npos;
  const std::string argument = has_colon ? spec.substr(colon + 1) : "";
  using Argument = TeleopEntry::Argument;
  const TeleopEntry* entry = teleopRegistry().find(name);
  const bool fits = entry && !(entry->argument == Argument::kNone && has_colon) &&
                    !(entry->argument == Argument::kRequired && argument.empty());
  if (!fits) throw InputError("--teleop '" + spec + "': expected " + teleopUsage());
  return entry->make(argument, robot);
}

}  // namespace gnm
