#include "robots/drivers/tello_state.h"

#include <cstdlib>
#include <map>
#include <sstream>

namespace gnm {

std::optional<TelloState> TelloState::parse(const std::string& text) {
  std::map<std::string, std::string> fields;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ';')) {
    const auto colon = part.find(':');
    if (colon == std::string::npos) continue;
    fields[part.substr(0, colon)] = part.substr(colon + 1);
  }
  if (!fields.count("bat") || !fields.count("yaw")) return std::nullopt;
  const auto number = [&](const char* key, double fallback) {
    const auto it = fields.find(key);
    if (it == fields.end()) return fallback;
    char* end = nullptr;
    const double v = std::strtod(it->second.c_str(), &end);
    return end == it->second.c_str() ? fallback : v;
  };
  TelloState s;
  s.battery = static_cast<int>(number("bat", -1));
  s.yaw_deg = number("yaw", 0);
  s.vgx = number("vgx", 0);
  s.vgy = number("vgy", 0);
  s.height_cm = number("h", 0);
  s.flight_time_s = number("time", 0);
  return s;
}

}  // namespace gnm
