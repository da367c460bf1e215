#include "eval/evaluation.h"

#include <fnmatch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "core/json_writer.h"
#include "policy/gnm_model.h"
#include "robots/sim/world_generator.h"

namespace gnm::eval {
namespace fs = std::filesystem;

namespace {
// Routes tried per route slot until one's teach traversal is clean.
constexpr int kRouteAttempts = 5;

std::string episodeId(const std::string& world, const std::string& robot, int route,
                      const std::string& degradation, Method m) {
  return world + "/" + robot + "/r" + std::to_string(route) + "/" + degradation + "/" + toString(m);
}

std::string fileSafe(std::string s) {
  for (char& c : s)
    if (c == '/' || c == ' ') c = '_';
  return s;
}

std::shared_ptr<const sim::World> openWorld(const WorldSpec& w, const fs::path& out,
                                            std::string* file) {
  if (!w.generate) {
    *file = fs::absolute(w.file).string();
    return sim::World::loadShared(w.file);
  }
  fs::create_directories(out / "worlds");
  *file = fs::absolute(out / "worlds" / (fileSafe(w.name) + ".ot")).string();
  auto world = std::make_shared<const sim::World>(sim::generateWorld(*w.generate));
  world->save(*file);
  return world;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}
}  // namespace

bool matchesFilters(const std::string& id, const std::vector<std::string>& filters) {
  if (filters.empty()) return true;
  for (const std::string& f : filters) {
    const std::string pattern = f.find('*') == std::string::npos ? "*" + f + "*" : f;
    if (fnmatch(pattern.c_str(), id.c_str(), 0) == 0) return true;
  }
  return false;
}

EvalReport runSuite(const Suite& suite, const EvalOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  EvalReport report;
  report.suite = suite.file;
  report.model = suite.model;
  fs::create_directories(options.out);
  std::size_t total = 0;
  for (const WorldSpec& w : suite.worlds)
    for (const RobotSpec& r : suite.robots)
      for (int k = 0; k < w.routes.count; ++k)
        for (const DegradationSpec& d : suite.degradations)
          for (Method m : suite.methods)
            total += matchesFilters(episodeId(w.name, r.name, k, d.name, m), options.filters);
  if (total == 0) return report;
  auto model = GnmModel::load(suite.model);
  report.model = model->name() + " (" + suite.model + ")";
  std::size_t done = 0;

  for (const WorldSpec& w : suite.worlds) {
    std::shared_ptr<const sim::World> world;
    std::string world_file;
    for (const RobotSpec& r : suite.robots) {
      for (int k = 0; k < w.routes.count; ++k) {
        std::vector<EpisodeRecord> todo;
        for (const DegradationSpec& d : suite.degradations)
          for (Method m : suite.methods) {
            EpisodeRecord e;
            e.id = episodeId(w.name, r.name, k, d.name, m);
            if (!matchesFilters(e.id, options.filters)) continue;
            e.world = w.name;
            e.robot = r.name;
            e.route = k;
            e.degradation = d.name;
            e.method = m;
            todo.push_back(e);
          }
        if (todo.empty()) continue;
        if (!world) world = openWorld(w, options.out, &world_file);
        const fs::path dir =
            options.out / "episodes" / fileSafe(w.name + "-" + r.name + "-r" + std::to_string(k));
        fs::remove_all(dir);
        fs::create_directories(dir);

        // The teach traversal: the first route whose scripted drive is clean.
        std::optional<TeachRun> teach;
        std::string why = "no route found";
        for (int a = 0; a < kRouteAttempts && !teach; ++a) {
          const auto path = planTeachRoute(*world, r.config, w.routes, k, a, &why);
          if (!path) continue;
          const fs::path map_dir = dir / ("teach" + std::to_string(a));
          TeachRun t = recordTeach(world, r.config, *path, map_dir, suite.limits.lost_steps + a);
          if (t.completed && t.nodes >= 2) {
            path->save((dir / "route.yaml").string());
            teach = std::move(t);
          } else {
            why = "teach traversal " + t.outcome + " with " + std::to_string(t.collisions) +
                  " collisions";
          }
        }
        std::optional<fs::path> gnm_map;
        for (EpisodeRecord& e : todo) {
          if (options.on_start) options.on_start(e.id, done, total);
          if (!teach) {
            e.skipped = why;
          } else {
            e.teach_length = teach->length();
            try {
              if (e.method == Method::kGnm && !gnm_map) {
                gnm_map = dir / "map_gnm";
                buildGnmMap(teach->map_dir, *gnm_map, *model);
              }
              EpisodeSpec s;
              s.id = e.id;
              s.world = world;
              s.world_file = world_file;
              s.robot = r.config;
              s.method = e.method;
              for (const DegradationSpec& d : suite.degradations)
                if (d.name == e.degradation) s.degradations = d.degradations;
              s.start_noise = suite.start_noise;
              s.limits = suite.limits;
              s.success_radius = suite.success_radius;
              s.map_dir = e.method == Method::kGnm ? *gnm_map : teach->map_dir;
              e.run_dir = dir / fileSafe(e.degradation + "-" + toString(e.method));
              s.run_dir = e.run_dir;
              s.seed = 1 + 7919 * static_cast<std::uint64_t>(k) + w.routes.seed;
              e.result = runEpisode(s, *teach, *model);
              e.ran = true;
            } catch (const std::exception& ex) {
              e.skipped = std::string("error: ") + ex.what();
            }
          }
          ++done;
          report.episodes.push_back(e);
          if (options.on_episode) options.on_episode(e, done, total);
        }
      }
    }
  }
  report.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::ofstream(options.out / "results.json") << report.json() << "\n";
  return report;
}

std::vector<Cell> EvalReport::cells() const {
  std::vector<Cell> out;
  std::map<std::tuple<std::string, std::string, std::string>, std::vector<const EpisodeRecord*>>
      groups;
  std::vector<std::tuple<std::string, std::string, std::string>> order;
  for (const EpisodeRecord& e : episodes) {
    const auto key = std::make_tuple(std::string(toString(e.method)), e.degradation, e.robot);
    if (!groups.count(key)) order.push_back(key);
    groups[key].push_back(&e);
  }
  for (const auto& key : order) {
    Cell c;
    std::tie(c.method, c.degradation, c.robot) = key;
    std::vector<double> success, progress, collisions, time, ratio;
    for (const EpisodeRecord* e : groups[key]) {
      if (!e->ran) {
        ++c.skipped;
        continue;
      }
      ++c.episodes;
      success.push_back(e->result.success);
      progress.push_back(e->result.progress);
      collisions.push_back(static_cast<double>(e->result.collisions));
      time.push_back(e->result.time);
      if (e->result.success) ratio.push_back(e->result.path_ratio);
    }
    c.success = mean(success);
    c.progress = mean(progress);
    c.collisions = mean(collisions);
    c.time = mean(time);
    c.path_ratio = mean(ratio);
    out.push_back(c);
  }
  return out;
}

std::string EvalReport::table() const {
  const std::vector<Cell> all = cells();
  std::vector<std::string> robots;
  std::vector<std::pair<std::string, std::string>> rows;
  for (const Cell& c : all) {
    if (std::find(robots.begin(), robots.end(), c.robot) == robots.end()) robots.push_back(c.robot);
    const auto row = std::make_pair(c.method, c.degradation);
    if (std::find(rows.begin(), rows.end(), row) == rows.end()) rows.push_back(row);
  }
  std::ostringstream os;
  char buf[128];
  std::snprintf(buf, sizeof buf, "%-9s %-20s", "method", "degradation");
  os << buf;
  for (const std::string& r : robots) {
    std::snprintf(buf, sizeof buf, " %-18s", r.c_str());
    os << buf;
  }
  os << "\n";
  for (const auto& [method, degradation] : rows) {
    std::snprintf(buf, sizeof buf, "%-9s %-20s", method.c_str(), degradation.c_str());
    os << buf;
    for (const std::string& r : robots) {
      std::string cell = "-";
      for (const Cell& c : all)
        if (c.method == method && c.degradation == degradation && c.robot == r) {
          std::snprintf(buf, sizeof buf, "%.2f (%.2f) n=%zu%s", c.success, c.progress, c.episodes,
                        c.skipped ? "*" : "");
          cell = buf;
        }
      std::snprintf(buf, sizeof buf, " %-18s", cell.c_str());
      os << buf;
    }
    os << "\n";
  }
  os << "cells: success rate (mean progress toward the goal), n episodes; * some skipped\n";
  return os.str();
}

std::string EvalReport::json() const {
  JsonWriter j;
  j.beginObject().field("format", "gnm-eval-results/1").field("suite", suite);
  j.field("model", model).field("wall_seconds", wall_seconds);
  j.key("cells").beginArray();
  for (const Cell& c : cells()) {
    j.beginObject().field("method", c.method).field("degradation", c.degradation);
    j.field("robot", c.robot).field("episodes", static_cast<long long>(c.episodes));
    j.field("skipped", static_cast<long long>(c.skipped)).field("success", c.success);
    j.field("progress", c.progress).field("collisions", c.collisions);
    j.field("path_ratio", c.path_ratio).field("time", c.time).endObject();
  }
  j.endArray().key("episodes").beginArray();
  for (const EpisodeRecord& e : episodes) {
    const EpisodeResult& r = e.result;
    j.beginObject().field("id", e.id).field("world", e.world).field("robot", e.robot);
    j.field("route", e.route).field("degradation", e.degradation);
    j.field("method", toString(e.method)).field("ran", e.ran);
    if (!e.ran) {
      j.field("skipped", e.skipped).endObject();
      continue;
    }
    j.field("success", r.success).field("reached", r.reached).field("outcome", r.outcome);
    j.field("reason", r.reason).field("final_distance", r.final_distance);
    j.field("progress", r.progress).field("collisions", static_cast<long long>(r.collisions));
    j.field("path_ratio", r.path_ratio).field("time", r.time);
    j.field("steps", static_cast<long long>(r.steps)).field("step_ms", r.step_ms);
    j.field("route_length", e.teach_length).field("map_nodes", static_cast<long long>(r.map_nodes));
    j.key("start").numbers({r.start.x(), r.start.y(), r.start.yaw()});
    j.field("start_clearance", r.start_clearance);
    j.field("run_log", e.run_dir.string()).endObject();
  }
  j.endArray().endObject();
  return j.str();
}

}  // namespace gnm::eval
