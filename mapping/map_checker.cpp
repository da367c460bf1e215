#include "mapping/map_checker.h"

#include <sqlite3.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "core/errors.h"
#include "mapping/map_lock.h"
#include "mapping/map_store.h"
#include "mapping/sqlite_db.h"
#include "mapping/sqlite_statement.h"
#include "mapping/topo_map.h"

namespace gnm {
namespace fs = std::filesystem;

namespace {

const unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
constexpr const char* kQuarantineDir = "quarantine";
constexpr const char* kQuarantineReport = "report.txt";
constexpr const char* kSalvageFile = "graph.sqlite.salvage";
// integrity_check stops after this many complaints (the report shows them on one line).
constexpr int kIntegrityComplaints = 5;
constexpr std::size_t kProblemTextLimit = 300;

std::string imageProblem(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return "missing";
  {
    std::ifstream f(file, std::ios::binary);
    unsigned char head[8] = {};
    f.read(reinterpret_cast<char*>(head), 8);
    if (f.gcount() != 8 || !std::equal(head, head + 8, kPngSignature)) return "not a PNG";
  }
  // The signature is not enough: a truncated file has it too. Decode the whole image.
  cv::Mat image;
  try {
    image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
  }
  if (image.empty()) return "does not decode (truncated or damaged)";
  return "";
}

std::string fileStamp() {
  std::string s = utcNow();
  std::replace(s.begin(), s.end(), ':', '-');
  return s;
}

// MAP/quarantine/: files --repair could not fix, moved aside rather than deleted, with one
// line each in report.txt.
class Quarantine {
 public:
  explicit Quarantine(fs::path map) : map_(std::move(map)) {}

  // Moves MAP/rel into the quarantine; returns the new name relative to the map.
  std::string move(const std::string& rel, const std::string& why) {
    std::error_code ec;
    fs::create_directories(map_ / kQuarantineDir, ec);
    if (ec) throw InputError((map_ / kQuarantineDir).string() + ": " + ec.message());
    const std::string base = fs::path(rel).filename().string();
    std::string target = std::string(kQuarantineDir) + "/" + base;
    for (int i = 1; fs::exists(map_ / target, ec); ++i)
      target = std::string(kQuarantineDir) + "/" + base + "." + std::to_string(i);
    fs::rename(map_ / rel, map_ / target, ec);
    if (ec)
      throw InputError((map_ / rel).string() + ": cannot move it to quarantine (" + ec.message() +
                       ")");
    note(rel + ": " + why + "; moved to " + target);
    return target;
  }

  void note(const std::string& line) {
    std::error_code ec;
    fs::create_directories(map_ / kQuarantineDir, ec);
    std::ofstream(map_ / kQuarantineDir / kQuarantineReport, std::ios::app)
        << utcNow() << " " << line << "\n";
  }

 private:
  fs::path map_;
};

struct Bridge {
  double distance;
  EdgeKind kind;
};

// Rebuilds MAP/graph.sqlite from every row that can still be read, moves the damaged file (with
// its -wal and -shm) to the quarantine and says what was read. InputError when nothing could be.
std::string salvageDatabase(const fs::path& dir, Quarantine& quarantine) {
  const auto lock = MapWriterLock::acquire(dir);
  const fs::path file = dir / MapStore::kDatabaseFile;
  const fs::path fresh = dir / kSalvageFile;
  std::error_code ec;
  fs::remove(fresh, ec);
  std::ostringstream how;
  std::size_t metadata_rows = 0, node_rows = 0;
  {
    SqliteDb src(file, SqliteDb::Access::kReadWrite);
    SqliteDb dst(fresh, SqliteDb::Access::kCreate);
    dst.exec(MapStore::schemaSql());
    dst.exec("BEGIN");
    // A format-1 database has no edge pose columns: its edges are read without (pose NULL).
    std::vector<const char*> edge_columns = {"source", "target", "distance", "kind", "model"};
    {
      sqlite3_stmt* probe = nullptr;
      if (sqlite3_prepare_v2(src.handle(),
                             "SELECT pose_x, pose_y, pose_yaw, pose_sd_xy, pose_sd_yaw FROM edges",
                             -1, &probe, nullptr) == SQLITE_OK)
        edge_columns.insert(edge_columns.end(),
                            {"pose_x", "pose_y", "pose_yaw", "pose_sd_xy", "pose_sd_yaw"});
      sqlite3_finalize(probe);
    }
    const std::pair<const char*, std::vector<const char*>> tables[] = {
        {"metadata", {"key", "value"}},
        {"traversals", {"id", "robot", "started", "source"}},
        {"nodes", {"id", "image", "x", "y", "yaw", "time", "traversal", "name"}},
        {"tags", {"node", "tag"}},
        {"edges", edge_columns},
        {"embeddings", {"node", "model", "vector"}}};
    for (const auto& [table, columns] : tables) {
      std::string cols, marks;
      for (const char* c : columns) {
        cols += std::string(cols.empty() ? "" : ", ") + c;
        marks += marks.empty() ? "?" : ", ?";
      }
      sqlite3_stmt* sel = nullptr;
      std::string stop;
      std::size_t n = 0;
      const std::string select = "SELECT " + cols + " FROM " + table;
      if (sqlite3_prepare_v2(src.handle(), select.c_str(), -1, &sel, nullptr) != SQLITE_OK) {
        stop = sqlite3_errmsg(src.handle());
      } else {
        const std::string insert = std::string("INSERT OR IGNORE INTO ") + table + " (" + cols +
                                   ") VALUES (" + marks + ")";
        sqlite3_stmt* raw = nullptr;
        sqlite3_prepare_v2(dst.handle(), insert.c_str(), -1, &raw, nullptr);
        int rc;
        while ((rc = sqlite3_step(sel)) == SQLITE_ROW) {
          for (int i = 0; i < static_cast<int>(columns.size()); ++i)
            sqlite3_bind_value(raw, i + 1, sqlite3_column_value(sel, i));
          if (sqlite3_step(raw) == SQLITE_DONE) ++n;
          sqlite3_reset(raw);
        }
        sqlite3_finalize(raw);
        if (rc != SQLITE_DONE) stop = sqlite3_errmsg(src.handle());
      }
      sqlite3_finalize(sel);
      if (std::string(table) == "metadata") metadata_rows = n;
      if (std::string(table) == "nodes") node_rows = n;
      how << (how.tellp() > 0 ? ", " : "") << table << " " << n
          << (stop.empty() ? "" : " (then: " + stop + ")");
    }
    if (metadata_rows == 0 && node_rows == 0) {
      dst.exec("ROLLBACK");
      throw InputError(file.string() +
                       ": damaged beyond repair: no metadata or node row can be "
                       "read (" +
                       how.str().substr(0, kProblemTextLimit) + "); nothing changed");
    }
    // What a map needs and the damage took: defaults, and no row naming a lost node.
    SqliteStatement put(dst, "INSERT OR IGNORE INTO metadata (key, value) VALUES (?, ?)");
    const std::pair<const char*, std::string> defaults[] = {
        {"format_version", std::to_string(MapStore::kFormatVersion)},
        {"robot", ""},
        {"model", ""},
        {"created", utcNow()},
        {"gnm_version", GNM_VERSION},
        {"locked", "0"},
        {"revision", "0"}};
    for (const auto& [k, v] : defaults) put.bind(1, std::string(k)).bind(2, v).run();
    dst.exec("UPDATE metadata SET value = CAST(value AS INTEGER) + 1 WHERE key = 'revision'");
    // The rebuilt file has this gnm's schema, whatever format the damaged one was.
    SqliteStatement format(dst,
                           "UPDATE metadata SET value = ? WHERE key = 'format_version' AND "
                           "CAST(value AS INTEGER) < ?");
    format.bind(1, std::to_string(MapStore::kFormatVersion)).bind(2, MapStore::kFormatVersion);
    format.run();
    for (const char* t : {"tags", "embeddings"})
      dst.exec(std::string("DELETE FROM ") + t + " WHERE node NOT IN (SELECT id FROM nodes)");
    dst.exec(
        "DELETE FROM edges WHERE source NOT IN (SELECT id FROM nodes) OR target NOT IN (SELECT "
        "id FROM nodes)");
    dst.exec("COMMIT");
  }
  // The damaged file and its WAL go together: a stale -wal beside the new file would be replayed
  // into it.
  const std::string damaged = std::string(MapStore::kDatabaseFile) + "." + fileStamp();
  for (const char* suffix : {"", "-wal", "-shm"}) {
    const std::string rel = std::string(MapStore::kDatabaseFile) + suffix;
    if (!fs::exists(dir / rel, ec)) continue;
    fs::create_directories(dir / kQuarantineDir, ec);
    fs::rename(dir / rel, dir / kQuarantineDir / (damaged + suffix), ec);
    if (ec)
      throw InputError((dir / rel).string() + ": cannot move the damaged database aside (" +
                       ec.message() + ")");
  }
  fs::rename(fresh, file, ec);
  if (ec)
    throw InputError(fresh.string() + ": cannot put the rebuilt database in place (" +
                     ec.message() + ")");
  const std::string text = "rebuilt the database from what could be read (" + how.str() +
                           "); the damaged one is " + kQuarantineDir + "/" + damaged;
  quarantine.note(text);
  return text;
}

// Everything but the salvage: see checkMap().
MapCheckReport inspect(const fs::path& dir, bool repair, bool* damaged) {
  MapCheckReport r;
  *damaged = false;
  try {
    MapStore store = MapStore::open(
        dir, MapStore::OpenOptions{repair ? MapStore::Access::kWrite : MapStore::Access::kRead,
                                   false, false});
    if (repair) store.requireWritable();
    r.format_version = store.metadata().format_version;
    SqliteDb& db = store.database();
    {
      SqliteStatement q(db, "PRAGMA integrity_check(" + std::to_string(kIntegrityComplaints) + ")");
      std::string all;
      while (q.step()) all += (all.empty() ? "" : "; ") + q.text(0);
      r.integrity = all.empty() ? "no answer" : all.substr(0, kProblemTextLimit);
    }
    if (r.integrity != "ok") {
      *damaged = true;
      if (repair) return r;  // rebuilt first, then checked again
    }
    std::set<NodeId> ids;
    std::set<std::string> referenced;
    std::map<NodeId, std::string> names;
    {
      SqliteStatement q(db, "SELECT id, image, name FROM nodes ORDER BY id");
      while (q.step()) {
        const NodeId id = q.int64(0);
        const std::string image = q.text(1);
        ids.insert(id);
        referenced.insert(image);
        if (!q.isNull(2)) names[id] = q.text(2);
        const std::string problem = imageProblem(dir / image);
        if (!problem.empty()) r.bad_images.emplace_back(id, image + ": " + problem);
      }
    }
    r.nodes = ids.size();
    std::set<NodeId> bad_nodes;
    for (const auto& [id, why] : r.bad_images) bad_nodes.insert(id);
    auto gone = [&](NodeId id) { return !ids.count(id); };
    TopoMap graph;  // the good part, for the component count
    for (NodeId id : ids) {
      if (bad_nodes.count(id)) continue;
      MapNode n;
      n.id = id;
      graph.addNode(n);
    }
    std::map<std::pair<NodeId, NodeId>, Bridge> edges;  // the sound edges, for bridging
    {
      SqliteStatement q(db, "SELECT source, target, distance, kind FROM edges");
      while (q.step()) {
        const NodeId a = q.int64(0), b = q.int64(1);
        ++r.edges;
        if (gone(a) || gone(b)) {
          r.dangling_edges.emplace_back(a, b);
          continue;
        }
        EdgeKind kind = EdgeKind::kManual;
        try {
          kind = edgeKindFromString(q.text(3));
        } catch (const std::exception&) {
        }
        edges[{a, b}] = {std::max(0.0, q.real(2)), kind};
      }
    }
    {
      SqliteStatement q(db, "SELECT count(*) FROM tags WHERE node NOT IN (SELECT id FROM nodes)");
      r.dangling_tags = q.step() ? static_cast<std::size_t>(q.int64(0)) : 0;
      SqliteStatement e(db,
                        "SELECT count(*) FROM embeddings WHERE node NOT IN (SELECT id FROM nodes)");
      r.dangling_embeddings = e.step() ? static_cast<std::size_t>(e.int64(0)) : 0;
    }
    std::error_code ec;
    if (fs::is_directory(dir / MapStore::kImagesDir, ec)) {
      for (const auto& entry : fs::directory_iterator(dir / MapStore::kImagesDir, ec)) {
        const std::string rel =
            std::string(MapStore::kImagesDir) + "/" + entry.path().filename().string();
        if (entry.path().extension() == ".tmp")
          r.partial_images.push_back(rel);
        else if (!referenced.count(rel))
          r.orphan_images.push_back(rel);
      }
      std::sort(r.partial_images.begin(), r.partial_images.end());
      std::sort(r.orphan_images.begin(), r.orphan_images.end());
    }

    // Removing a bad node must not cut the paths through it: each predecessor gets an edge to
    // each successor with the two distances summed (temporal when both were).
    std::vector<MapEdge> bridges;
    if (repair && !bad_nodes.empty()) {
      for (NodeId n : bad_nodes) {
        std::vector<std::pair<NodeId, Bridge>> in, out;
        for (const auto& [key, e] : edges) {
          if (key.second == n && key.first != n) in.emplace_back(key.first, e);
          if (key.first == n && key.second != n) out.emplace_back(key.second, e);
        }
        for (auto it = edges.begin(); it != edges.end();)
          it = (it->first.first == n || it->first.second == n) ? edges.erase(it) : std::next(it);
        for (const auto& [p, ein] : in)
          for (const auto& [s, eout] : out) {
            if (p == s || edges.count({p, s})) continue;
            const EdgeKind kind =
                ein.kind == EdgeKind::kTemporal && eout.kind == EdgeKind::kTemporal
                    ? EdgeKind::kTemporal
                    : EdgeKind::kLinked;
            edges[{p, s}] = {ein.distance + eout.distance, kind};
            bridges.push_back({p, s, ein.distance + eout.distance, kind, ""});
          }
      }
      // A bridge whose end is itself bad was removed again with it.
      bridges.erase(std::remove_if(bridges.begin(), bridges.end(),
                                   [&](const MapEdge& e) {
                                     return !edges.count({e.from, e.to});
                                   }),
                    bridges.end());
    }
    for (const auto& [key, e] : edges)
      if (graph.hasNode(key.first) && graph.hasNode(key.second))
        graph.addEdge({key.first, key.second, e.distance, e.kind, ""});
    r.components = graph.components().size();

    if (repair && !r.clean()) {
      Quarantine quarantine(dir);
      SqliteDb::Transaction tx(db);
      std::size_t removed = 0;
      SqliteStatement del_node(db, "DELETE FROM nodes WHERE id = ?");
      SqliteStatement del_node_edges(db, "DELETE FROM edges WHERE source = ?1 OR target = ?1");
      SqliteStatement del_node_tags(db, "DELETE FROM tags WHERE node = ?");
      SqliteStatement del_node_emb(db, "DELETE FROM embeddings WHERE node = ?");
      for (NodeId id : bad_nodes) {
        del_node_edges.bind(1, id).run();
        del_node_tags.bind(1, id).run();
        del_node_emb.bind(1, id).run();
        del_node.bind(1, id).run();
        ++removed;
      }
      SqliteStatement add_edge(db,
                               "INSERT OR IGNORE INTO edges (source, target, distance, kind, "
                               "model) VALUES (?, ?, ?, ?, 'repair')");
      for (const auto& e : bridges) {
        add_edge.bind(1, e.from).bind(2, e.to).bind(3, e.distance).bind(4, toString(e.kind)).run();
        ++r.edges_bridged;
      }
      SqliteStatement del_edge(db, "DELETE FROM edges WHERE source = ? AND target = ?");
      for (const auto& [a, b] : r.dangling_edges) {
        del_edge.bind(1, a).bind(2, b).run();
        ++removed;
      }
      db.exec("DELETE FROM tags WHERE node NOT IN (SELECT id FROM nodes)");
      db.exec("DELETE FROM embeddings WHERE node NOT IN (SELECT id FROM nodes)");
      removed += r.dangling_tags + r.dangling_embeddings;
      db.exec("UPDATE metadata SET value = CAST(value AS INTEGER) + 1 WHERE key = 'revision'");
      tx.commit();
      // After the commit: the rows are gone, so the files are no node's any more.
      for (const auto& [id, why] : r.bad_images) {
        const std::string image = why.substr(0, why.find(": "));
        const std::string problem = why.substr(why.find(": ") + 2);
        const std::string who =
            "node " + std::to_string(id) + (names.count(id) ? " '" + names[id] + "'" : "");
        if (fs::exists(dir / image, ec))
          r.quarantined.push_back(quarantine.move(image, who + " removed: " + problem));
        else
          quarantine.note(image + ": " + who + " removed: " + problem);
      }
      for (const auto& rel : r.partial_images) {
        if (fs::remove(dir / rel, ec)) ++r.files_removed;
      }
      r.rows_removed = removed;
      r.repaired = true;
    }
  } catch (const SqliteDb::Damaged& e) {
    *damaged = true;
    r.readable = false;
    r.problem = e.what();
  } catch (const std::exception& e) {
    // Whatever else a damaged or foreign file makes fail: reported, never thrown.
    r.readable = false;
    r.problem = e.what();
  }
  return r;
}

}  // namespace

bool MapCheckReport::clean() const {
  return readable && !unfinished && integrity == "ok" && bad_images.empty() &&
         dangling_edges.empty() && dangling_tags == 0 && dangling_embeddings == 0 &&
         partial_images.empty();
}

std::string MapCheckReport::summary() const {
  std::ostringstream s;
  if (unfinished)
    return repaired ? "an unfinished map (a recording stopped before its first node): cleared, "
                      "ready for `gnm map record`"
                    : "an unfinished map (a recording stopped before its first node)";
  if (!readable) return "unreadable: " + problem;
  s << nodes << " nodes, " << edges << " edges, " << components << " component"
    << (components == 1 ? "" : "s") << "; ";
  if (clean()) {
    s << "ok";
  } else {
    s << bad_images.size() << " nodes with bad images, " << dangling_edges.size()
      << " dangling edges, " << dangling_tags << " dangling tags, " << dangling_embeddings
      << " dangling embeddings, " << partial_images.size() << " partial image files";
    if (integrity != "ok") s << ", database: " << integrity;
  }
  if (!orphan_images.empty()) s << "; " << orphan_images.size() << " unreferenced images (kept)";
  if (repaired) {
    s << "; repaired: " << rows_removed << " rows and " << files_removed << " files removed";
    if (edges_bridged) s << ", " << edges_bridged << " edges bridging removed nodes";
    if (!quarantined.empty()) s << ", " << quarantined.size() << " files moved to quarantine/";
  }
  if (!salvage.empty()) s << "; " << salvage;
  return s.str();
}

MapCheckReport checkMap(const fs::path& dir, bool repair) {
  if (MapStore::isUnfinished(dir)) {
    MapCheckReport r;
    r.unfinished = true;
    r.integrity = "ok";
    if (repair) {
      try {
        r.files_removed = MapStore::clearUnfinished(dir);
        r.repaired = true;
      } catch (const InputError& e) {
        r.readable = false;
        r.problem = e.what();
      }
    }
    return r;
  }
  bool damaged = false;
  MapCheckReport r = inspect(dir, repair, &damaged);
  if (!repair || !damaged) return r;
  std::string how;
  try {
    Quarantine quarantine(dir);
    how = salvageDatabase(dir, quarantine);
  } catch (const InputError& e) {
    // Nothing to recommend: --repair is what just failed.
    r.readable = false;
    r.problem = std::string(e.what()).substr(0, 2 * kProblemTextLimit);
    return r;
  }
  MapCheckReport after = inspect(dir, true, &damaged);
  if (!after.readable || damaged) {
    after.readable = false;
    after.problem = "the rebuilt database does not check either (" +
                    (after.problem.empty() ? after.integrity : after.problem) + ")";
  }
  after.salvage = how;
  after.repaired = true;
  return after;
}

}  // namespace gnm
