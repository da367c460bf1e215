#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "eval/episode.h"
#include "eval/suite.h"

namespace gnm::eval {

struct EpisodeRecord {
  std::string id;  // world/robot/rK/degradation/method
  std::string world, robot, degradation;
  int route = 0;
  Method method = Method::kGnm;
  bool ran = false;
  std::string skipped;  // why it did not run (no route, teach traversal failed, an error)
  EpisodeResult result;
  double teach_length = 0;    // metres of the teach route
  std::filesystem::path run_dir;
};

// One cell of the paper-style table: the episodes of one (method, degradation, robot).
struct Cell {
  std::string method, degradation, robot;
  std::size_t episodes = 0, skipped = 0;
  double success = 0, progress = 0, collisions = 0, time = 0;
  double path_ratio = 0;  // mean over the successful episodes (0 when none)
};

struct EvalReport {
  std::string suite, model;
  std::vector<EpisodeRecord> episodes;
  double wall_seconds = 0;

  std::vector<Cell> cells() const;
  // Robots as columns, (method, degradation) as rows: "success (progress)".
  std::string table() const;
  std::string json() const;
};

struct EvalOptions {
  std::filesystem::path out;
  // fnmatch patterns on episode ids; a pattern with no '*' matches as a substring. Empty: all.
  std::vector<std::string> filters;
  // Called after every episode (done, total) and when one starts.
  std::function<void(const EpisodeRecord&, std::size_t done, std::size_t total)> on_episode;
  std::function<void(const std::string& id, std::size_t done, std::size_t total)> on_start;
};

bool matchesFilters(const std::string& id, const std::vector<std::string>& filters);

// Every (world, robot, route, degradation, method) of the suite that passes the filters: for
// each (world, robot, route) the teach traversal is recorded once (a route whose teach
// traversal touches an obstacle is replaced by the next seed), the chain map is the authors'
// and its pruned, linked copy this project's; then each degradation and method navigates.
// Everything is written under options.out (worlds/, episodes/ID/..., results.json).
EvalReport runSuite(const Suite& suite, const EvalOptions& options);

}  // namespace gnm::eval
