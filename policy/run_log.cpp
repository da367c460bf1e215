#include "policy/run_log.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <ctime>
#include <opencv2/imgcodecs.hpp>

#include "core/config_node.h"
#include "core/errors.h"
#include "core/json_writer.h"

namespace gnm {
namespace fs = std::filesystem;
namespace {

std::string utcNowIso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void pose(JsonWriter& j, const std::string& key, const Pose2& p) {
  j.key(key).numbers({p.x(), p.y(), p.yaw()});
}

Pose2 readPose(const YAML::Node& n, const std::string& where) {
  if (!n.IsSequence() || n.size() != 3) throw InputError(where + ": expected a pose [x, y, yaw]");
  return Pose2(n[0].as<double>(), n[1].as<double>(), n[2].as<double>());
}

}  // namespace

RunLog::RunLog(fs::path dir, RunLogMeta meta) : dir_(std::move(dir)), meta_(std::move(meta)) {
  std::error_code ec;
  if (fs::exists(dir_, ec) && !(fs::is_directory(dir_, ec) && fs::is_empty(dir_, ec)))
    throw InputError(dir_.string() + ": the run log folder already exists and is not empty");
  fs::create_directories(dir_, ec);
  if (ec) throw InputError(dir_.string() + ": cannot create the run log folder: " + ec.message());
  if (meta_.frames) fs::create_directories(dir_ / kFramesDir, ec);
  if (meta_.created.empty()) meta_.created = utcNowIso();
  steps_.open(dir_ / kStepsFile);
  events_.open(dir_ / kEventsFile);
  if (!steps_ || !events_) throw InputError(dir_.string() + ": cannot write the run log there");
  writeMeta();
}

void RunLog::writeMeta() const {
  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "format" << YAML::Value << RunLogMeta::kFormat;
  y << YAML::Key << "created" << YAML::Value << meta_.created;
  if (!meta_.finished.empty()) y << YAML::Key << "finished" << YAML::Value << meta_.finished;
  y << YAML::Key << "robot" << YAML::Value << meta_.robot;
  y << YAML::Key << "robot_file" << YAML::Value << meta_.robot_file;
  y << YAML::Key << "map" << YAML::Value << meta_.map;
  y << YAML::Key << "model" << YAML::Value << meta_.model;
  y << YAML::Key << "goal" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "kind" << YAML::Value << meta_.goal_kind;
  y << YAML::Key << "value" << YAML::Value << meta_.goal_value;
  y << YAML::Key << "node" << YAML::Value << meta_.goal_node << YAML::EndMap;
  y << YAML::Key << "frame_rate" << YAML::Value << meta_.frame_rate;
  if (!meta_.world.empty()) {
    y << YAML::Key << "sim" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "world" << YAML::Value << meta_.world;
    if (meta_.sim_start) {
      y << YAML::Key << "start" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << meta_.sim_start->x() << meta_.sim_start->y() << meta_.sim_start->yaw() << YAML::EndSeq;
    }
    y << YAML::EndMap;
  }
  y << YAML::Key << "frames" << YAML::Value << meta_.frames;
  y << YAML::Key << "outcome" << YAML::Value << meta_.outcome;
  y << YAML::Key << "reason" << YAML::Value << meta_.reason;
  y << YAML::Key << "steps" << YAML::Value << meta_.steps;
  y << YAML::Key << "duration" << YAML::Value << meta_.duration;
  y << YAML::EndMap;
  const fs::path tmp = dir_ / (std::string(kMetaFile) + ".tmp");
  {
    std::ofstream f(tmp);
    f << "# gnm navigation run log: steps.jsonl, events.jsonl (see policy/run_log.h)\n"
      << y.c_str() << "\n";
    if (!f) throw InputError(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, dir_ / kMetaFile);
}

std::string RunLog::stepJson(const RunLogStep& s) {
  JsonWriter j;
  j.beginObject().field("t", s.t).field("seq", s.seq);
  j.key("node");
  s.node ? j.value(*s.node) : j.null();
  j.field("distance", s.distance).field("best", s.best).field("best_distance", s.best_distance);
  j.field("relocalised", s.relocalised).field("lost", s.lost);
  j.key("subgoal");
  s.subgoal ? j.value(*s.subgoal) : j.null();
  j.field("subgoal_distance", s.subgoal_distance);
  j.field("remaining", static_cast<long long>(s.remaining)).field("mode", s.mode);
  j.field("v", s.command.v).field("vy", s.command.vy).field("w", s.command.w);
  pose(j, "odom", s.odometry);
  if (s.true_pose) pose(j, "true_pose", *s.true_pose);
  if (s.bearing) j.field("bearing", *s.bearing);
  if (s.taught_pose) {
    pose(j, "taught", *s.taught_pose);
    j.field("taught_remaining", s.taught_remaining);
    j.field("mount_yaw", s.mount_yaw);
  }
  if (s.parallax) pose(j, "parallax", *s.parallax);
  if (s.parallax_motion) j.field("parallax_motion", true);
  if (s.bridged) j.field("bridged", true);
  if (s.verified) j.field("verified", true);
  j.field("context_span", s.context_span).field("compute_ms", s.compute_ms);
  if (!s.why.empty()) {
    // One key a stage: where a stage decided twice (localise, then bridged), the last stands
    // after the first, joined.
    std::vector<std::pair<std::string, std::string>> joined;
    for (const auto& [stage, decision] : s.why) {
      auto it = std::find_if(joined.begin(), joined.end(),
                             [&](const auto& e) { return e.first == stage; });
      if (it == joined.end())
        joined.emplace_back(stage, decision);
      else
        it->second += "; " + decision;
    }
    j.key("why").beginObject();
    for (const auto& [stage, decision] : joined) j.field(stage, decision);
    j.endObject();
  }
  j.endObject();
  return j.str();
}

std::string RunLog::eventJson(const RunLogEvent& e) {
  JsonWriter j;
  j.beginObject().field("t", e.t).field("kind", e.kind).field("message", e.message).endObject();
  return j.str();
}

void RunLog::step(const RunLogStep& s, const cv::Mat* frame) {
  steps_ << stepJson(s) << "\n" << std::flush;
  ++meta_.steps;
  if (meta_.frames && frame && !frame->empty()) {
    char name[32];
    std::snprintf(name, sizeof name, "%06llu.png", s.seq);
    cv::imwrite((dir_ / kFramesDir / name).string(), *frame);
  }
}

void RunLog::event(const RunLogEvent& e) { events_ << eventJson(e) << "\n" << std::flush; }

void RunLog::finish(const std::string& outcome, const std::string& reason, double duration) {
  meta_.outcome = outcome;
  meta_.reason = reason;
  meta_.duration = duration;
  meta_.finished = utcNowIso();
  writeMeta();
}

RunLogData RunLog::read(const fs::path& dir) {
  RunLogData d;
  const fs::path meta_file = dir / kMetaFile;
  if (!fs::exists(meta_file))
    throw InputError(dir.string() + ": not a run log (no " + kMetaFile + ")");
  const ConfigNode m = ConfigNode::loadFile(meta_file.string());
  const std::string format = m.string("format");
  if (format != RunLogMeta::kFormat)
    m.fail("format", std::string("'") + RunLogMeta::kFormat + "', got '" + format + "'");
  RunLogMeta& meta = d.meta;
  meta.created = m.stringOr("created", "");
  meta.finished = m.stringOr("finished", "");
  meta.robot = m.stringOr("robot", "");
  meta.robot_file = m.stringOr("robot_file", "");
  meta.map = m.stringOr("map", "");
  meta.model = m.stringOr("model", "");
  if (auto g = m.optionalChild("goal")) {
    meta.goal_kind = g->stringOr("kind", "");
    meta.goal_value = g->stringOr("value", "");
    meta.goal_node = g->integerOr("node", -1);
  }
  meta.frame_rate = m.numberOr("frame_rate", 0);
  if (auto s = m.optionalChild("sim")) {
    meta.world = s->stringOr("world", "");
    if (s->has("start")) {
      const auto v = s->numbers("start", 3);
      meta.sim_start = Pose2(v[0], v[1], v[2]);
    }
  }
  meta.frames = m.booleanOr("frames", false);
  meta.outcome = m.stringOr("outcome", "");
  meta.reason = m.stringOr("reason", "");
  meta.steps = static_cast<std::size_t>(m.numberOr("steps", 0));
  meta.duration = m.numberOr("duration", 0);

  auto lines = [&](const char* file, auto&& each) {
    std::ifstream f(dir / file);
    if (!f) throw InputError((dir / file).string() + ": missing from the run log");
    std::string line;
    int n = 0;
    while (std::getline(f, line)) {
      ++n;
      if (line.empty()) continue;
      const std::string where = (dir / file).string() + ":" + std::to_string(n);
      try {
        each(YAML::Load(line), where);  // JSON is YAML's flow syntax
      } catch (const YAML::Exception& e) {
        throw InputError(where + ": not a JSON object (" + e.msg + ")");
      }
    }
  };
  lines(kStepsFile, [&](const YAML::Node& n, const std::string& where) {
    if (!n.IsMap()) throw InputError(where + ": expected a JSON object");
    RunLogStep s;
    s.t = n["t"].as<double>();
    s.seq = n["seq"].as<unsigned long long>(0);
    if (n["node"] && !n["node"].IsNull()) s.node = n["node"].as<long long>();
    s.distance = n["distance"].as<double>(0);
    s.best = n["best"].as<long long>(-1);
    s.best_distance = n["best_distance"].as<double>(0);
    s.relocalised = n["relocalised"].as<bool>(false);
    s.lost = n["lost"].as<bool>(false);
    if (n["subgoal"] && !n["subgoal"].IsNull()) s.subgoal = n["subgoal"].as<long long>();
    s.subgoal_distance = n["subgoal_distance"].as<double>(0);
    s.remaining = n["remaining"].as<std::size_t>(0);
    s.mode = n["mode"].as<std::string>("");
    s.command.v = n["v"].as<double>(0);
    s.command.vy = n["vy"].as<double>(0);
    s.command.w = n["w"].as<double>(0);
    if (n["odom"]) s.odometry = readPose(n["odom"], where + ": odom");
    if (n["true_pose"]) s.true_pose = readPose(n["true_pose"], where + ": true_pose");
    if (n["bearing"]) s.bearing = n["bearing"].as<double>();
    if (n["taught"]) {
      s.taught_pose = readPose(n["taught"], where + ": taught");
      s.taught_remaining = n["taught_remaining"].as<double>(0);
      s.mount_yaw = n["mount_yaw"].as<double>(0);
    }
    if (n["parallax"]) s.parallax = readPose(n["parallax"], where + ": parallax");
    s.parallax_motion = n["parallax_motion"].as<bool>(false);
    s.bridged = n["bridged"].as<bool>(false);
    s.verified = n["verified"].as<bool>(false);
    s.context_span = n["context_span"].as<double>(0);
    if (const YAML::Node why = n["why"]; why && why.IsMap())
      for (const auto& kv : why)
        s.why.emplace_back(kv.first.as<std::string>(), kv.second.as<std::string>());
    s.compute_ms = n["compute_ms"].as<double>(0);
    d.steps.push_back(s);
  });
  lines(kEventsFile, [&](const YAML::Node& n, const std::string& where) {
    if (!n.IsMap()) throw InputError(where + ": expected a JSON object");
    d.events.push_back(
        {n["t"].as<double>(0), n["kind"].as<std::string>(""), n["message"].as<std::string>("")});
  });
  return d;
}

}  // namespace gnm
