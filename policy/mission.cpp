#include "policy/mission.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>

#include "core/config_node.h"
#include "core/errors.h"
#include "core/text.h"

namespace gnm {
namespace {

// Whether a path from the mission file names a file (a directory): false for a path the system
// cannot even look up (a component too long, say), which the caller reports as missing.
bool fileExists(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::exists(p, ec);
}
bool directoryExists(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_directory(p, ec);
}

namespace fs = std::filesystem;

// Errors inside the steps list, where ConfigNode has no accessor for lists of mappings: the same
// "file:line: key: expected ..." form, placed with the YAML marks.
struct StepReader {
  std::string file;
  fs::path base;
  double default_time_limit = Mission::kDefaultTimeLimit;
  MissionStep::OnFailure default_on_failure = MissionStep::OnFailure::kAbort;
  int default_retries = 0;

  static int lineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }
  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& expected) const {
    throw ConfigError(file, lineOf(at), key, expected);
  }
  static std::string shown(const YAML::Node& n) {
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }
  double positive(const YAML::Node& n, const std::string& key) const {
    double v = 0;
    try {
      if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "");
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, key, "expected a number > 0 (seconds), got " + shown(n));
    }
    if (!(v >= Mission::kMinSeconds && v < Mission::kMaxSeconds))
      fail(n, key, "expected seconds in [0.01, 1e6), got " + n.Scalar());
    return v;
  }
  void onFailure(const YAML::Node& n, const std::string& key, MissionStep::OnFailure& f,
                 int& retries) const {
    const std::string expected = "expected abort, skip or retry N (N >= 1), got " + shown(n);
    if (!n.IsScalar()) fail(n, key, expected);
    const std::string s = n.Scalar();
    if (s == "abort") {
      f = MissionStep::OnFailure::kAbort;
      retries = 0;
    } else if (s == "skip") {
      f = MissionStep::OnFailure::kSkip;
      retries = 0;
    } else if (s.rfind("retry", 0) == 0) {
      const std::string rest = s.substr(5);
      const auto first = rest.find_first_not_of(' ');
      const std::string num = first == std::string::npos ? "" : rest.substr(first);
      if (num.empty() || num.find_first_not_of("0123456789") != std::string::npos ||
          num.size() > 4 || std::stoi(num) < 1)
        fail(n, key, expected);
      f = MissionStep::OnFailure::kRetry;
      retries = std::stoi(num);
    } else {
      fail(n, key, expected);
    }
  }

  std::vector<MissionStep> steps(const YAML::Node& list, const std::string& key) const {
    if (!list.IsSequence() || list.size() == 0)
      fail(list, key,
           "expected a non-empty list of steps (go, wait or repeat), got " + shown(list));
    std::vector<MissionStep> out;
    for (std::size_t i = 0; i < list.size(); ++i)
      out.push_back(step(list[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }

  MissionStep step(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap())
      fail(n, key, "expected a step (go: ..., wait: S or repeat: N), got " + shown(n));
    MissionStep s;
    s.label = key;
    s.line = lineOf(n);
    int kinds = 0;
    for (const char* k : {"go", "wait", "repeat"}) kinds += n[k] ? 1 : 0;
    if (kinds == 0 && n.size() > 0) {
      const YAML::Node k = n.begin()->first;
      fail(k, key + "." + k.Scalar(), "unknown step; expected go, wait or repeat");
    }
    if (kinds != 1) fail(n, key, "expected exactly one of go, wait or repeat");
    auto allow = [&](std::initializer_list<const char*> keys) {
      for (const auto& kv : n) {
        const std::string k = kv.first.Scalar();
        bool ok = false;
        for (const char* a : keys) ok = ok || k == a;
        if (!ok) {
          std::string list;
          for (const char* a : keys) list += (list.empty() ? "" : ", ") + std::string(a);
          fail(kv.first, key + "." + k, "unknown key; expected one of: " + list);
        }
      }
    };
    if (n["go"]) {
      allow({"go", "time_limit", "on_failure"});
      s.kind = MissionStep::Kind::kGo;
      const YAML::Node g = n["go"];
      const std::string gk = key + ".go";
      if (!g.IsMap() || g.size() != 1)
        fail(g, gk, "expected one of {node: ID}, {name: NAME} or {image: FILE}, got " + shown(g));
      const std::string what = g.begin()->first.Scalar();
      const YAML::Node v = g.begin()->second;
      if (!v.IsScalar() || v.Scalar().empty())
        fail(v, gk + "." + what, "expected a value, got " + shown(v));
      if (what == "node") {
        s.goal.kind = GoalSpec::Kind::kNode;
        if (v.Scalar().find_first_not_of("0123456789") != std::string::npos)
          fail(v, gk + ".node", "expected a node id (a whole number), got " + shown(v));
        s.goal.value = v.Scalar();
      } else if (what == "name") {
        s.goal.kind = GoalSpec::Kind::kName;
        s.goal.value = v.Scalar();
      } else if (what == "image") {
        s.goal.kind = GoalSpec::Kind::kImage;
        const fs::path p =
            fs::path(v.Scalar()).is_absolute() ? fs::path(v.Scalar()) : base / v.Scalar();
        if (!fileExists(p))
          fail(v, gk + ".image",
               "expected an image file, " + excerpt(p.string()) + " does not exist");
        s.goal.value = p.lexically_normal().string();
      } else {
        fail(g.begin()->first, gk + "." + what, "unknown goal; expected node, name or image");
      }
      s.time_limit =
          n["time_limit"] ? positive(n["time_limit"], key + ".time_limit") : default_time_limit;
      s.on_failure = default_on_failure;
      s.retries = default_retries;
      if (n["on_failure"]) onFailure(n["on_failure"], key + ".on_failure", s.on_failure, s.retries);
    } else if (n["wait"]) {
      allow({"wait"});
      s.kind = MissionStep::Kind::kWait;
      s.seconds = positive(n["wait"], key + ".wait");
    } else {
      allow({"repeat", "steps"});
      s.kind = MissionStep::Kind::kRepeat;
      const YAML::Node r = n["repeat"];
      int times = 0;
      try {
        times = r.as<int>();
      } catch (const YAML::Exception&) {
        fail(r, key + ".repeat", "expected a whole number >= 1, got " + shown(r));
      }
      if (times < 1) fail(r, key + ".repeat", "expected a whole number >= 1, got " + shown(r));
      s.times = times;
      if (!n["steps"]) fail(n, key + ".steps", "missing: the steps to repeat");
      s.steps = steps(n["steps"], key + ".steps");
    }
    return s;
  }
};

std::size_t countGo(const std::vector<MissionStep>& steps) {
  std::size_t n = 0;
  for (const auto& s : steps) {
    if (s.kind == MissionStep::Kind::kGo) ++n;
    if (s.kind == MissionStep::Kind::kRepeat) n += s.times * countGo(s.steps);
  }
  return n;
}

}  // namespace

const char* toString(MissionStep::OnFailure f) {
  switch (f) {
    case MissionStep::OnFailure::kAbort:
      return "abort";
    case MissionStep::OnFailure::kSkip:
      return "skip";
    case MissionStep::OnFailure::kRetry:
      return "retry";
  }
  return "?";
}

std::size_t Mission::goCount() const { return countGo(steps); }

Mission Mission::load(const std::string& path) {
  if (!fileExists(path)) throw InputError(excerpt(path) + ": no such mission file");
  const ConfigNode root = ConfigNode::loadFile(path);
  root.allowOnly({"format", "robot", "map", "model", "sim", "log", "defaults", "steps"});
  Mission m;
  m.file = path;
  const fs::path base = fs::absolute(path).parent_path();
  auto rel = [&](const std::string& p) {
    return (fs::path(p).is_absolute() ? fs::path(p) : base / p).lexically_normal().string();
  };
  auto line = [&](const char* key) {
    const YAML::Node n = root.yaml()[key];
    return n && n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
  };
  if (root.has("format") && root.string("format") != kFormat)
    root.fail("format",
              std::string("expected ") + kFormat + ", got '" + root.string("format") + "'");
  // robot: a name from the catalog, or a file relative to the mission
  const std::string robot = root.string("robot");
  m.robot =
      (robot.find('/') != std::string::npos || robot.ends_with(".yaml") || robot.ends_with(".yml"))
          ? rel(robot)
          : robot;
  if (m.robot != robot && !fileExists(m.robot))
    root.fail("robot", "expected a robot name or file, " + excerpt(m.robot) + " does not exist");
  m.robot_line = line("robot");
  m.map = rel(root.string("map"));
  m.map_line = line("map");
  if (!directoryExists(m.map))
    root.fail("map", "expected a map directory, " + excerpt(m.map) + " is not one");
  m.model = rel(root.string("model"));
  m.model_line = line("model");
  if (!fileExists(m.model))
    root.fail("model",
              "expected a model bundle (NAME.yaml), " + excerpt(m.model) + " does not exist");
  if (root.has("log")) m.log = rel(root.string("log"));
  if (auto sim = root.optionalChild("sim")) {
    sim->allowOnly({"world", "start", "seed"});
    m.world = rel(sim->string("world"));
    m.world_line = line("sim");
    if (!fileExists(m.world))
      sim->fail("world",
                "expected a world file (.ot or .bt), " + excerpt(m.world) + " does not exist");
    if (sim->has("start")) {
      const auto v = sim->numbers("start", 3);
      m.start = Pose2(v[0], v[1], v[2]);
      const YAML::Node n = sim->yaml()["start"];
      m.start_line = n.Mark().line >= 0 ? n.Mark().line + 1 : m.world_line;
    }
    m.seed = static_cast<std::uint64_t>(sim->integerOr("seed", 1, NumberRange::nonNegative()));
  }
  StepReader reader;
  reader.file = root.file();
  reader.base = base;
  if (auto d = root.optionalChild("defaults")) {
    d->allowOnly({"time_limit", "on_failure"});
    reader.default_time_limit =
        d->numberOr("time_limit", kDefaultTimeLimit, NumberRange::closed(kMinSeconds, kMaxSeconds));
    if (d->has("on_failure"))
      reader.onFailure(d->yaml()["on_failure"], "defaults.on_failure", reader.default_on_failure,
                       reader.default_retries);
  }
  if (!root.has("steps")) root.fail("steps", "missing: the mission's steps (go, wait, repeat)");
  m.steps = reader.steps(root.yaml()["steps"], "steps");
  return m;
}

}  // namespace gnm
