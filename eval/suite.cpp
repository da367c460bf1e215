#include "eval/suite.h"

#include <filesystem>
#include <set>

#include "core/config_node.h"
#include "core/errors.h"
#include "robots/robot_catalog.h"

namespace gnm::eval {
namespace fs = std::filesystem;

const char* toString(Method m) { return m == Method::kGnm ? "gnm" : "authors"; }

namespace {

std::string relativeTo(const fs::path& base, const std::string& path) {
  const fs::path p(path);
  return p.is_absolute() ? p.string() : (base / p).lexically_normal().string();
}

RouteSpec readRoutes(const ConfigNode& n, RouteSpec r) {
  n.allowOnly({"count", "length", "seed", "margin"});
  r.count = n.integerOr("count", r.count, NumberRange::closed(1, 1000));
  r.length = n.numberOr("length", r.length, NumberRange::closed(1, 500));
  r.seed = static_cast<std::uint64_t>(n.integerOr("seed", static_cast<int>(r.seed),
                                                  NumberRange::closed(0, 2e9)));
  r.margin = n.numberOr("margin", r.margin, NumberRange::closed(0, 2));
  return r;
}

WorldSpec readWorld(const ConfigNode& n, const std::string& name, const fs::path& base,
                    const RouteSpec& routes) {
  n.allowOnly({"file", "generate", "routes"});
  WorldSpec w;
  w.name = name;
  w.line = n.line();
  if (n.has("file") == n.has("generate"))
    n.fail("", "expected exactly one of file: W.ot or generate: {style, seed, size}");
  if (n.has("file")) {
    w.file = relativeTo(base, n.string("file"));
    if (!fs::is_regular_file(w.file))
      n.fail("file", "expected a world file (.ot or .bt); no such file " + w.file);
  } else {
    const ConfigNode g = n.child("generate");
    g.allowOnly({"style", "seed", "size", "resolution"});
    sim::GeneratorOptions o;
    try {
      o.style = sim::parseWorldStyle(g.string("style"));
    } catch (const ConfigError&) {
      throw;
    } catch (const InputError& e) {
      g.fail("style", std::string("expected a world style: ") + e.what());
    }
    o.seed = static_cast<std::uint64_t>(
        g.integer("seed", NumberRange::closed(static_cast<double>(Suite::kMinHeldOutSeed), 2e9)));
    if (g.has("size")) {
      const auto s = g.numbers("size", 2, NumberRange::closed(sim::kMinWorldSide,
                                                              sim::kMaxWorldSide));
      o.width = s[0];
      o.depth = s[1];
    }
    o.resolution = g.numberOr("resolution", o.resolution,
                              NumberRange::closed(sim::kMinResolution, sim::kMaxResolution));
    w.generate = o;
  }
  w.routes = n.has("routes") ? readRoutes(n.child("routes"), routes) : routes;
  return w;
}

}  // namespace

Suite Suite::load(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  root.allowOnly({"format", "description", "model", "methods", "robots", "worlds", "routes",
                  "start_noise", "success_radius", "limits", "degradations"});
  Suite s;
  s.file = path;
  const fs::path base = fs::absolute(path).parent_path();
  if (root.string("format") != kFormat)
    root.fail("format", std::string("expected ") + kFormat + ", got '" + root.string("format") +
                            "'");
  s.description = root.stringOr("description", "");

  s.model = relativeTo(base, root.string("model"));
  if (!fs::is_regular_file(s.model))
    root.fail("model", "expected a model bundle (NAME.yaml); no such file " + s.model);

  std::set<std::string> seen;
  for (const std::string& m : root.strings("methods")) {
    if (m != "gnm" && m != "authors")
      root.fail("methods", "expected gnm or authors, got '" + m + "'");
    if (!seen.insert(m).second) root.fail("methods", "'" + m + "' is listed twice");
    s.methods.push_back(m == "gnm" ? Method::kGnm : Method::kAuthors);
  }
  if (s.methods.empty()) root.fail("methods", "expected at least one of gnm, authors");

  // Robot files named relative to the suite are found next to it; names come from the catalogue.
  const RobotCatalog catalog;
  for (const std::string& r : root.strings("robots")) {
    const std::string local = relativeTo(base, r);
    try {
      const bool file = r.find('/') != std::string::npos || r.ends_with(".yaml");
      s.robots.push_back({r, file ? RobotConfig::load(local) : catalog.load(r)});
    } catch (const ConfigError&) {
      throw;
    } catch (const InputError& e) {
      root.fail("robots", "expected a robot name or file: " + std::string(e.what()));
    }
  }
  if (s.robots.empty()) root.fail("robots", "expected at least one robot");

  RouteSpec routes;
  if (root.has("routes")) routes = readRoutes(root.child("routes"), routes);
  const ConfigNode worlds = root.child("worlds");
  for (const std::string& name : worlds.keys())
    s.worlds.push_back(readWorld(worlds.child(name), name, base, routes));
  if (s.worlds.empty()) root.fail("worlds", "expected at least one world");

  if (const auto n = root.optionalChild("start_noise")) {
    n->allowOnly({"position", "yaw_deg"});
    s.start_noise.position = n->numberOr("position", s.start_noise.position,
                                         NumberRange::closed(0, 2));
    s.start_noise.yaw_deg = n->numberOr("yaw_deg", s.start_noise.yaw_deg,
                                        NumberRange::closed(0, 180));
  }
  s.success_radius = root.numberOr("success_radius", s.success_radius, NumberRange::positive());
  if (const auto n = root.optionalChild("limits")) {
    n->allowOnly({"time_factor", "min_time", "lost_steps"});
    s.limits.time_factor = n->numberOr("time_factor", s.limits.time_factor,
                                       NumberRange::positive());
    s.limits.min_time = n->numberOr("min_time", s.limits.min_time, NumberRange::positive());
    s.limits.lost_steps = n->integerOr("lost_steps", s.limits.lost_steps,
                                       NumberRange::closed(1, 1000));
  }
  if (const auto n = root.optionalChild("degradations")) {
    for (const std::string& name : n->keys())
      s.degradations.push_back({name, sim::Degradations::fromNode(n->child(name))});
  }
  if (s.degradations.empty()) s.degradations.push_back({"none", {}});
  return s;
}

}  // namespace gnm::eval
