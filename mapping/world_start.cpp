#include "mapping/world_start.h"

#include <cstdio>
#include <sstream>

#include "core/errors.h"
#include "mapping/sqlite_db.h"
#include "mapping/sqlite_statement.h"

namespace gnm {
namespace {

std::string keyOf(int traversal) {
  return "traversal." + std::to_string(traversal) + ".world_start";
}

}  // namespace

void saveWorldStart(MapStore& store, int traversal, const Pose2& pose) {
  store.requireWritable();
  char value[96];
  std::snprintf(value, sizeof value, "%.17g %.17g %.17g", pose.x(), pose.y(), pose.yaw());
  SqliteStatement put(store.database(),
                      "INSERT OR REPLACE INTO metadata (key, value) VALUES (?, ?)");
  put.bind(1, keyOf(traversal)).bind(2, std::string(value)).run();
}

std::optional<Pose2> loadWorldStart(MapStore& store, int traversal) {
  SqliteStatement q(store.database(), "SELECT value FROM metadata WHERE key = ?");
  q.bind(1, keyOf(traversal));
  if (!q.step()) return std::nullopt;
  const std::string text = q.text(0);
  std::istringstream in(text);
  double x = 0, y = 0, yaw = 0;
  std::string rest;
  if (!(in >> x >> y >> yaw) || (in >> rest))
    throw InputError((store.dir() / MapStore::kDatabaseFile).string() + ": metadata." +
                     keyOf(traversal) + ": expected 'x y yaw', got '" + text + "'");
  return Pose2(x, y, yaw);
}

TeachStart teachStart(MapStore& store, const TopoMap& map) {
  for (int t : map.traversals()) {
    const auto nodes = map.traversalNodes(t);
    if (nodes.empty()) continue;
    TeachStart s;
    s.node = nodes.front();
    s.traversal = t;
    const auto world = loadWorldStart(store, t);
    const auto& odometry = map.node(s.node).odometry;
    if (world && odometry) s.pose = *world * *odometry;
    return s;
  }
  throw InputError(store.dir().string() + ": the map has no nodes");
}

}  // namespace gnm
