#include "mapping/map_store.h"

#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "core/errors.h"
#include "mapping/sqlite_db.h"
#include "mapping/sqlite_statement.h"

namespace gnm {
namespace fs = std::filesystem;

namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE metadata (
  key   TEXT PRIMARY KEY,
  value TEXT NOT NULL
) WITHOUT ROWID;
CREATE TABLE traversals (
  id      INTEGER PRIMARY KEY,
  robot   TEXT NOT NULL,
  started TEXT NOT NULL,
  source  TEXT NOT NULL
);
CREATE TABLE nodes (
  id        INTEGER PRIMARY KEY,
  image     TEXT NOT NULL UNIQUE,
  x         REAL,
  y         REAL,
  yaw       REAL,
  time      REAL NOT NULL,
  traversal INTEGER NOT NULL,
  name      TEXT UNIQUE,
  CHECK ((x IS NULL) = (y IS NULL) AND (x IS NULL) = (yaw IS NULL))
);
CREATE INDEX nodes_by_traversal ON nodes (traversal, time);
CREATE TABLE tags (
  node INTEGER NOT NULL REFERENCES nodes (id) ON DELETE CASCADE,
  tag  TEXT NOT NULL,
  PRIMARY KEY (node, tag)
) WITHOUT ROWID;
CREATE TABLE edges (
  source   INTEGER NOT NULL REFERENCES nodes (id) ON DELETE CASCADE,
  target   INTEGER NOT NULL REFERENCES nodes (id) ON DELETE CASCADE,
  distance REAL NOT NULL CHECK (distance >= 0),
  kind     TEXT NOT NULL CHECK (kind IN ('temporal', 'linked', 'manual')),
  model    TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (source, target),
  CHECK (source <> target)
) WITHOUT ROWID;
CREATE INDEX edges_by_target ON edges (target);
CREATE TABLE embeddings (
  node   INTEGER NOT NULL REFERENCES nodes (id) ON DELETE CASCADE,
  model  TEXT NOT NULL,
  vector BLOB NOT NULL,
  PRIMARY KEY (node, model)
) WITHOUT ROWID;
)sql";

std::string imageName(NodeId id) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s/%06lld.png", MapStore::kImagesDir, static_cast<long long>(id));
  return buf;
}

void configureConnection(SqliteDb& db, bool write) {
  if (write) {
    db.exec("PRAGMA foreign_keys = ON");
    // WAL: readers never block the recorder and see whole transactions only. NORMAL is durable
    // against a killed process (the WAL is in the OS's hands once written).
    db.exec("PRAGMA journal_mode = WAL");
    db.exec("PRAGMA synchronous = NORMAL");
  }
}

}  // namespace

std::string utcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

MapStore::MapStore(fs::path dir, std::unique_ptr<SqliteDb> db, bool write_access)
    : dir_(std::move(dir)), db_(std::move(db)), write_access_(write_access) {}
MapStore::MapStore(MapStore&&) noexcept = default;
MapStore& MapStore::operator=(MapStore&&) noexcept = default;
MapStore::~MapStore() = default;

bool MapStore::exists(const fs::path& dir) { return fs::exists(dir / kDatabaseFile); }

MapStore MapStore::create(const fs::path& dir, const std::string& robot, const std::string& model) {
  if (exists(dir))
    throw InputError(dir.string() +
                     ": a map already exists there (use --append to add a traversal)");
  std::error_code ec;
  if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
    throw InputError(dir.string() +
                     ": exists and is not an empty folder; give a new map directory");
  fs::create_directories(dir / kImagesDir, ec);
  if (ec) throw InputError(dir.string() + ": cannot create the map folder (" + ec.message() + ")");
  const fs::path tmp = dir / (std::string(kDatabaseFile) + ".new");
  fs::remove(tmp);
  {
    SqliteDb db(tmp, SqliteDb::Access::kCreate);
    db.exec(kSchema);
    SqliteDb::Transaction tx(db);
    SqliteStatement put(db, "INSERT INTO metadata (key, value) VALUES (?, ?)");
    const std::pair<const char*, std::string> rows[] = {
        {"format_version", std::to_string(kFormatVersion)},
        {"robot", robot},
        {"model", model},
        {"created", utcNow()},
        {"gnm_version", GNM_VERSION},
        {"locked", "0"},
        {"revision", "0"}};
    for (const auto& [k, v] : rows) put.bind(1, std::string(k)).bind(2, v).run();
    tx.commit();
  }
  // The database appears under its real name only once complete.
  fs::rename(tmp, dir / kDatabaseFile);
  MapStore store = open(dir, OpenOptions{Access::kWrite, false});
  store.loaded_revision_ = 0;
  return store;
}

MapStore MapStore::open(const fs::path& dir, OpenOptions options) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": no such map directory");
  if (!exists(dir))
    throw InputError(dir.string() + ": not a gnm map (no " + kDatabaseFile + " in it)");
  const bool write = options.access == Access::kWrite;
  auto db = std::make_unique<SqliteDb>(
      dir / kDatabaseFile, write ? SqliteDb::Access::kReadWrite : SqliteDb::Access::kReadOnly);
  MapStore store(dir, std::move(db), write);
  if (write && !store.db_->readOnly()) configureConnection(*store.db_, true);
  try {
    store.readMetadata();
  } catch (const InputError&) {
    // A WAL database in a folder nobody may write cannot make its -shm file; read it as an
    // immutable file (no writer can be at work there) or report the first error.
    if (::access(dir.c_str(), W_OK) == 0) throw;
    store.db_ = std::make_unique<SqliteDb>(dir / kDatabaseFile, SqliteDb::Access::kImmutable);
    store.readMetadata();
  }
  if (options.verify_images) store.verifyImages();
  return store;
}

void MapStore::readMetadata() {
  std::map<std::string, std::string> kv;
  {
    const std::string file = (dir_ / kDatabaseFile).string();
    // The first read is where a damaged or foreign file shows itself.
    sqlite3_stmt* probe = nullptr;
    const int rc =
        sqlite3_prepare_v2(db_->handle(), "SELECT key, value FROM metadata", -1, &probe, nullptr);
    sqlite3_finalize(probe);
    if (rc != SQLITE_OK) {
      const std::string msg = sqlite3_errmsg(db_->handle());
      if (msg.find("no such table") != std::string::npos)
        throw InputError(file + ": not a gnm map database (no metadata table)");
      db_->fail(rc, "reading the metadata");
    }
    SqliteStatement q(*db_, "SELECT key, value FROM metadata");
    while (q.step()) kv[q.text(0)] = q.text(1);
    auto need = [&](const char* key) -> const std::string& {
      const auto it = kv.find(key);
      if (it == kv.end())
        throw InputError(file + ": metadata." + key + ": missing (not a gnm map, or damaged)");
      return it->second;
    };
    const std::string& version = need("format_version");
    try {
      std::size_t used = 0;
      metadata_.format_version = std::stoi(version, &used);
      if (used != version.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError(file + ": metadata.format_version: expected an integer, got '" + version +
                       "'");
    }
    if (metadata_.format_version > kFormatVersion)
      throw InputError(file + ": metadata.format_version: the map is format " + version +
                       ", newer than this gnm reads (up to " + std::to_string(kFormatVersion) +
                       "); upgrade gnm");
    if (metadata_.format_version < 1)
      throw InputError(file + ": metadata.format_version: expected 1.." +
                       std::to_string(kFormatVersion) + ", got " + version);
    metadata_.robot = kv["robot"];
    metadata_.model = kv["model"];
    metadata_.created = kv["created"];
    metadata_.gnm_version = kv["gnm_version"];
    metadata_.locked = kv["locked"] == "1";
    metadata_.revision = kv.count("revision") ? std::stoll(kv["revision"]) : 0;
  }
}

void MapStore::verifyImages() const {
  SqliteStatement q(*db_, "SELECT id, image FROM nodes ORDER BY id");
  std::size_t missing = 0;
  std::string first;
  while (q.step()) {
    const std::string image = q.text(1);
    if (!fs::exists(dir_ / image)) {
      if (missing++ == 0)
        first = (dir_ / image).string() + " (node " + std::to_string(q.int64(0)) + ")";
    }
  }
  if (missing)
    throw InputError(dir_.string() + ": " + std::to_string(missing) + " node image" +
                     (missing == 1 ? " is" : "s are") + " missing, first " + first +
                     "; `gnm map check --repair` drops such nodes");
}

std::vector<TraversalInfo> MapStore::traversals() const {
  std::vector<TraversalInfo> out;
  SqliteStatement q(*db_, "SELECT id, robot, started, source FROM traversals ORDER BY id");
  while (q.step()) out.push_back({static_cast<int>(q.int64(0)), q.text(1), q.text(2), q.text(3)});
  return out;
}

std::string MapStore::readOnlyReason() const {
  if (!write_access_) return "opened for reading";
  if (db_->readOnly()) return (dir_ / kDatabaseFile).string() + " is not writable";
  if (::access((dir_ / kImagesDir).c_str(), W_OK) != 0)
    return (dir_ / kImagesDir).string() + " is not writable";
  if (metadata_.locked) return "locked; `gnm map edit MAP -c unlock` unlocks it";
  return "";
}

void MapStore::requireWritable() const {
  const std::string why = readOnlyReason();
  if (!why.empty()) throw InputError(dir_.string() + ": the map is read-only (" + why + ")");
}

TopoMap MapStore::load() {
  // One read transaction, so the nodes, tags and edges are one consistent snapshot even while a
  // recorder appends.
  db_->exec("BEGIN");
  TopoMap map;
  try {
    {
      SqliteStatement q(*db_, "SELECT value FROM metadata WHERE key = 'revision'");
      loaded_revision_ = q.step() ? std::stoll(q.text(0)) : 0;
    }
    SqliteStatement nodes(
        *db_, "SELECT id, image, x, y, yaw, time, traversal, name FROM nodes ORDER BY id");
    while (nodes.step()) {
      MapNode n;
      n.id = nodes.int64(0);
      n.image = nodes.text(1);
      if (!nodes.isNull(2)) n.odometry = Pose2(nodes.real(2), nodes.real(3), nodes.real(4));
      n.time = nodes.real(5);
      n.traversal = static_cast<int>(nodes.int64(6));
      n.name = nodes.text(7);
      map.addNode(std::move(n));
    }
    SqliteStatement tags(*db_, "SELECT node, tag FROM tags ORDER BY node, tag");
    while (tags.step()) {
      const NodeId id = tags.int64(0);
      if (map.hasNode(id)) map.addTag(id, tags.text(1));
    }
    SqliteStatement edges(*db_, "SELECT source, target, distance, kind, model FROM edges");
    while (edges.step()) {
      MapEdge e;
      e.from = edges.int64(0);
      e.to = edges.int64(1);
      if (!map.hasNode(e.from) || !map.hasNode(e.to))
        throw InputError((dir_ / kDatabaseFile).string() + ": edge " + std::to_string(e.from) +
                         " -> " + std::to_string(e.to) +
                         " names a node that does not exist; `gnm map check --repair` drops it");
      e.distance = edges.real(2);
      e.kind = edgeKindFromString(edges.text(3));
      e.model = edges.text(4);
      map.addEdge(e);
    }
  } catch (...) {
    sqlite3_exec(db_->handle(), "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  db_->exec("COMMIT");
  return map;
}

void MapStore::bumpRevision() {
  SqliteStatement q(*db_, "SELECT value FROM metadata WHERE key = 'revision'");
  const std::int64_t current = q.step() ? std::stoll(q.text(0)) : 0;
  q.reset();
  if (current == loaded_revision_) loaded_revision_ = current + 1;
  metadata_.revision = current + 1;
  SqliteStatement u(*db_, "INSERT OR REPLACE INTO metadata (key, value) VALUES ('revision', ?)");
  u.bind(1, std::to_string(current + 1)).run();
}

void MapStore::writeMetaValue(const std::string& key, const std::string& value) {
  SqliteStatement u(*db_, "INSERT OR REPLACE INTO metadata (key, value) VALUES (?, ?)");
  u.bind(1, key).bind(2, value).run();
}

int MapStore::beginTraversal(const std::string& robot, const std::string& source) {
  requireWritable();
  SqliteDb::Transaction tx(*db_);
  SqliteStatement q(*db_,
                    "SELECT max(id) FROM (SELECT id FROM traversals UNION ALL "
                    "SELECT traversal AS id FROM nodes)");
  const int id = q.step() && !q.isNull(0) ? static_cast<int>(q.int64(0)) + 1 : 0;
  SqliteStatement ins(*db_,
                      "INSERT INTO traversals (id, robot, started, source) VALUES (?, ?, ?, ?)");
  ins.bind(1, id).bind(2, robot).bind(3, utcNow()).bind(4, source).run();
  if (!robot.empty()) writeMetaValue("robot", robot);
  bumpRevision();
  tx.commit();
  if (!robot.empty()) metadata_.robot = robot;
  return id;
}

NodeId MapStore::nextNodeId() const {
  SqliteStatement q(*db_, "SELECT max(id) FROM nodes");
  return q.step() && !q.isNull(0) ? q.int64(0) + 1 : 0;
}

std::string MapStore::writeImage(NodeId id, const cv::Mat& image) {
  requireWritable();
  if (image.empty()) throw std::invalid_argument("MapStore::writeImage: empty image");
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) throw std::runtime_error("cannot encode a PNG");
  const std::string name = imageName(id);
  const fs::path final_path = dir_ / name;
  const fs::path tmp = final_path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    f.close();
    if (!f) throw std::runtime_error(tmp.string() + ": cannot write the image");
  }
  fs::rename(tmp, final_path);
  return name;
}

void MapStore::appendNode(const MapNode& node, const std::optional<MapEdge>& edge_in) {
  requireWritable();
  SqliteDb::Transaction tx(*db_);
  SqliteStatement ins(*db_,
                      "INSERT INTO nodes (id, image, x, y, yaw, time, traversal, name) "
                      "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, node.id).bind(2, node.image);
  if (node.odometry) {
    ins.bind(3, node.odometry->x()).bind(4, node.odometry->y()).bind(5, node.odometry->yaw());
  }
  ins.bind(6, node.time).bind(7, node.traversal);
  if (!node.name.empty()) ins.bind(8, node.name);
  ins.run();
  SqliteStatement tag(*db_, "INSERT OR IGNORE INTO tags (node, tag) VALUES (?, ?)");
  for (const auto& t : node.tags) tag.bind(1, node.id).bind(2, t).run();
  if (edge_in) {
    SqliteStatement e(
        *db_, "INSERT INTO edges (source, target, distance, kind, model) VALUES (?, ?, ?, ?, ?)");
    e.bind(1, edge_in->from).bind(2, edge_in->to).bind(3, edge_in->distance);
    e.bind(4, toString(edge_in->kind)).bind(5, edge_in->model).run();
  }
  bumpRevision();
  tx.commit();
}

void MapStore::save(const TopoMap& map) {
  requireWritable();
  if (loaded_revision_ < 0) throw std::logic_error("MapStore::save() before load()");
  std::vector<std::string> doomed_images;
  {
    SqliteDb::Transaction tx(*db_);
    {
      SqliteStatement q(*db_, "SELECT value FROM metadata WHERE key = 'revision'");
      const std::int64_t current = q.step() ? std::stoll(q.text(0)) : 0;
      if (current != loaded_revision_)
        throw InputError(dir_.string() +
                         ": the map was changed by another process since it was loaded; nothing "
                         "saved (reopen it and repeat the edit)");
    }
    std::map<NodeId, std::string> existing;
    {
      SqliteStatement q(*db_, "SELECT id, image FROM nodes");
      while (q.step()) existing[q.int64(0)] = q.text(1);
    }
    SqliteStatement del(*db_, "DELETE FROM nodes WHERE id = ?");
    for (const auto& [id, image] : existing) {
      if (map.hasNode(id)) continue;
      del.bind(1, id).run();
      doomed_images.push_back(image);
    }
    db_->exec("UPDATE nodes SET name = NULL WHERE name IS NOT NULL");
    db_->exec("DELETE FROM tags");
    db_->exec("DELETE FROM edges");
    SqliteStatement up(
        *db_,
        "INSERT INTO nodes (id, image, x, y, yaw, time, traversal, name) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (id) DO UPDATE SET "
        "image = excluded.image, x = excluded.x, y = excluded.y, yaw = excluded.yaw, "
        "time = excluded.time, traversal = excluded.traversal, name = excluded.name");
    SqliteStatement tag(*db_, "INSERT INTO tags (node, tag) VALUES (?, ?)");
    for (const auto& [id, n] : map.nodes()) {
      up.bind(1, id).bind(2, n.image);
      if (n.odometry)
        up.bind(3, n.odometry->x()).bind(4, n.odometry->y()).bind(5, n.odometry->yaw());
      up.bind(6, n.time).bind(7, n.traversal);
      if (!n.name.empty()) up.bind(8, n.name);
      up.run();
      for (const auto& t : n.tags) tag.bind(1, id).bind(2, t).run();
    }
    SqliteStatement edge(
        *db_, "INSERT INTO edges (source, target, distance, kind, model) VALUES (?, ?, ?, ?, ?)");
    for (const auto& [key, e] : map.edges()) {
      edge.bind(1, e.from).bind(2, e.to).bind(3, e.distance).bind(4, toString(e.kind));
      edge.bind(5, e.model).run();
    }
    // Traversals the map uses but the table lacks (nodes built in memory) get a row.
    SqliteStatement trav(*db_,
                         "INSERT OR IGNORE INTO traversals (id, robot, started, source) "
                         "VALUES (?, ?, ?, 'edit')");
    for (int t : map.traversals()) trav.bind(1, t).bind(2, metadata_.robot).bind(3, utcNow()).run();
    bumpRevision();
    tx.commit();
  }
  std::set<std::string> still_used;
  for (const auto& [id, n] : map.nodes()) still_used.insert(n.image);
  for (const auto& image : doomed_images) {
    if (still_used.count(image)) continue;
    std::error_code ec;
    fs::remove(dir_ / image, ec);
  }
}

void MapStore::setModel(const std::string& model) {
  requireWritable();
  SqliteDb::Transaction tx(*db_);
  writeMetaValue("model", model);
  bumpRevision();
  tx.commit();
  metadata_.model = model;
}

void MapStore::setLocked(bool locked) {
  if (!write_access_ || db_->readOnly())
    throw InputError(dir_.string() + ": the map is read-only (" +
                     (write_access_ ? (dir_ / kDatabaseFile).string() + " is not writable"
                                    : std::string("opened for reading")) +
                     ")");
  SqliteDb::Transaction tx(*db_);
  writeMetaValue("locked", locked ? "1" : "0");
  bumpRevision();
  tx.commit();
  metadata_.locked = locked;
}

std::map<NodeId, std::vector<float>> MapStore::loadEmbeddings(const std::string& model) const {
  std::map<NodeId, std::vector<float>> out;
  SqliteStatement q(*db_, "SELECT node, vector FROM embeddings WHERE model = ?");
  q.bind(1, model);
  while (q.step()) {
    const auto bytes = q.blob(1);
    std::vector<float> v(bytes.size() / sizeof(float));
    std::memcpy(v.data(), bytes.data(), v.size() * sizeof(float));
    out[q.int64(0)] = std::move(v);
  }
  return out;
}

void MapStore::saveEmbeddings(const std::string& model,
                              const std::map<NodeId, std::vector<float>>& embeddings) {
  requireWritable();
  SqliteDb::Transaction tx(*db_);
  SqliteStatement ins(*db_,
                      "INSERT OR REPLACE INTO embeddings (node, model, vector) "
                      "SELECT ?1, ?2, ?3 WHERE EXISTS (SELECT 1 FROM nodes WHERE id = ?1)");
  for (const auto& [id, v] : embeddings)
    ins.bind(1, id).bind(2, model).bindBlob(3, v.data(), v.size() * sizeof(float)).run();
  // Embeddings do not change what the graph means, so they leave the revision alone: a cache.
  tx.commit();
}

}  // namespace gnm
