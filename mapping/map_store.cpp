#include "mapping/map_store.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sqlite3.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "core/errors.h"
#include "core/text.h"
#include "mapping/sqlite_db.h"
#include "mapping/sqlite_statement.h"

namespace gnm {
namespace fs = std::filesystem;

namespace {

// Format 2. The edges' pose_* columns: see kEdgePoseColumns.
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
  pose_x      REAL,
  pose_y      REAL,
  pose_yaw    REAL,
  pose_sd_xy  REAL,
  pose_sd_yaw REAL CHECK ((pose_x IS NULL) = (pose_y IS NULL)
                          AND (pose_x IS NULL) = (pose_yaw IS NULL)
                          AND (pose_x IS NULL) = (pose_sd_xy IS NULL)
                          AND (pose_x IS NULL) = (pose_sd_yaw IS NULL)
                          AND pose_sd_xy >= 0 AND pose_sd_yaw >= 0),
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

// Format 2's edge pose (MapEdge::pose: x, y, yaw of `target` in `source`'s frame, then the
// standard deviations), each column as kSchema declares it, in its order. All NULL where the pose
// is not known. A format-1 map gains them by ALTER TABLE ADD COLUMN, which cannot add a table
// constraint: hence the all-or-none CHECK sits on the last column, in kSchema too, so an upgraded
// map and a new one have the same columns and constraints.
constexpr std::pair<const char*, const char*> kEdgePoseColumns[] = {
    {"pose_x", "REAL"},
    {"pose_y", "REAL"},
    {"pose_yaw", "REAL"},
    {"pose_sd_xy", "REAL"},
    {"pose_sd_yaw",
     "REAL CHECK ((pose_x IS NULL) = (pose_y IS NULL) AND (pose_x IS NULL) = (pose_yaw IS NULL) "
     "AND (pose_x IS NULL) = (pose_sd_xy IS NULL) AND (pose_x IS NULL) = (pose_sd_yaw IS NULL) "
     "AND pose_sd_xy >= 0 AND pose_sd_yaw >= 0)"}};
constexpr const char* kInsertEdge =
    "INSERT INTO edges (source, target, distance, kind, model, pose_x, pose_y, pose_yaw, "
    "pose_sd_xy, pose_sd_yaw) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";

// Where an allocated name is taken by a file no row refers to (a frame a killed recorder wrote
// but never committed), the new image gets a suffixed name instead; this many are tried.
constexpr int kMaxNameAttempts = 100;
constexpr const char* kNextNodeIdKey = "next_node_id";
// What a create() killed half way leaves besides images/.
const char* const kUnfinishedLeftovers[] = {"graph.sqlite.new", "graph.sqlite.new-journal",
                                            "graph.sqlite.new-wal", "graph.sqlite.new-shm",
                                            MapWriterLock::kLockFile};

std::string imageName(NodeId id, int attempt = 0) {
  char buf[64];
  if (attempt == 0)
    std::snprintf(buf, sizeof buf, "%s/%06lld.png", MapStore::kImagesDir,
                  static_cast<long long>(id));
  else
    std::snprintf(buf, sizeof buf, "%s/%06lld-%d.png", MapStore::kImagesDir,
                  static_cast<long long>(id), attempt);
  return buf;
}

// "no space left on device while writing FILE", keeping errno's own words.
[[noreturn]] void failWrite(int err, const fs::path& file) {
  throw std::runtime_error(std::string(std::strerror(err)) + " while writing " + file.string());
}

// Writes `bytes` to `tmp` (replacing a stale one) and moves it to `final_path` unless a file is
// there: false when one is (the caller picks another name). Errors keep the first cause.
bool writeNoReplace(const fs::path& tmp, const fs::path& final_path,
                    const std::vector<unsigned char>& bytes) {
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) failWrite(errno, tmp);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      ::unlink(tmp.c_str());
      failWrite(err, tmp);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    failWrite(err, tmp);
  }
  int rc = ::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, final_path.c_str(), RENAME_NOREPLACE);
  if (rc != 0 && (errno == EINVAL || errno == ENOSYS)) {
    // A file system without RENAME_NOREPLACE: a hard link fails the same way on an existing name.
    rc = ::link(tmp.c_str(), final_path.c_str());
    if (rc == 0) ::unlink(tmp.c_str());
  }
  if (rc != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    if (err == EEXIST) return false;
    failWrite(err, final_path);
  }
  return true;
}

// metadata.revision as stored; a value that is not an integer is damage, not a crash.
std::int64_t revisionValue(const std::string& text, const fs::path& file) {
  try {
    std::size_t used = 0;
    const std::int64_t v = std::stoll(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  throw SqliteDb::Damaged(file.string() + ": metadata.revision: expected an integer, got '" +
                          excerpt(text) + "'; `gnm map check " + file.parent_path().string() +
                          " --repair` rebuilds it");
}

std::vector<unsigned char> encodePng(const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("MapStore: an empty image");
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) throw std::runtime_error("cannot encode a PNG");
  return png;
}

// Binds an edge to kInsertEdge's parameters; `to` replaces edge.to (appendNode's new node).
void bindEdge(SqliteStatement& q, const MapEdge& e, NodeId to) {
  q.bind(1, e.from).bind(2, to).bind(3, e.distance).bind(4, toString(e.kind)).bind(5, e.model);
  if (e.pose) {
    q.bind(6, e.pose->to_in_from.x()).bind(7, e.pose->to_in_from.y());
    q.bind(8, e.pose->to_in_from.yaw()).bind(9, e.pose->sd_xy).bind(10, e.pose->sd_yaw);
  }
}

// The names of a table's columns.
std::set<std::string> tableColumns(SqliteDb& db, const std::string& table) {
  std::set<std::string> names;
  SqliteStatement q(db, "SELECT name FROM pragma_table_info('" + table + "')");
  while (q.step()) names.insert(q.text(0));
  return names;
}

// Whether the edges table has format 2's pose columns (a format-1 map opened for reading has
// not: it is upgraded only when opened for writing).
bool hasEdgePose(SqliteDb& db) {
  const std::set<std::string> have = tableColumns(db, "edges");
  for (const auto& [name, type] : kEdgePoseColumns)
    if (!have.count(name)) return false;
  return true;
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

const char* MapStore::schemaSql() { return kSchema; }

bool MapStore::exists(const fs::path& dir) {
  std::error_code ec;
  return fs::exists(dir / kDatabaseFile, ec);
}

bool MapStore::isUnfinished(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec) || exists(dir)) return false;
  bool has_images = false;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name == kImagesDir && entry.is_directory(ec)) {
      has_images = true;
      // Only partial frames may be in it: a node's image means a database once existed.
      for (const auto& image : fs::directory_iterator(entry.path(), ec))
        if (image.path().extension() != ".tmp") return false;
      continue;
    }
    if (std::find(std::begin(kUnfinishedLeftovers), std::end(kUnfinishedLeftovers), name) ==
        std::end(kUnfinishedLeftovers))
      return false;
  }
  return has_images && !ec;
}

std::size_t MapStore::clearUnfinished(const fs::path& dir) {
  const auto lock = MapWriterLock::acquire(dir);
  if (!isUnfinished(dir))
    throw InputError(dir.string() + ": not an unfinished map; nothing cleared");
  return clearUnfinishedLocked(dir);
}

std::size_t MapStore::clearUnfinishedLocked(const fs::path& dir) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& image : fs::directory_iterator(dir / kImagesDir, ec))
    removed += fs::remove(image.path(), ec) ? 1 : 0;
  for (const char* name : kUnfinishedLeftovers)
    if (std::string(name) != MapWriterLock::kLockFile)
      removed += fs::remove(dir / name, ec) ? 1 : 0;
  if (ec)
    throw InputError(dir.string() + ": cannot clear the unfinished map (" + ec.message() + ")");
  return removed;
}

MapStore MapStore::create(const fs::path& dir, const std::string& robot, const std::string& model) {
  if (exists(dir))
    throw InputError(dir.string() +
                     ": a map already exists there (use --append to add a traversal)");
  std::error_code ec;
  const bool unfinished = isUnfinished(dir);
  const bool there = fs::exists(dir, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw InputError(dir.string().substr(0, 200) + ": cannot use this map folder (" + ec.message() +
                     ")");
  if (there && !unfinished && !(fs::is_directory(dir, ec) && fs::is_empty(dir, ec)))
    throw InputError(dir.string() +
                     ": exists and is not an empty folder; give a new map directory");
  fs::create_directories(dir / kImagesDir, ec);
  if (ec) throw InputError(dir.string() + ": cannot create the map folder (" + ec.message() + ")");
  // One creator at a time; then look again, since another may have finished meanwhile.
  auto lock = MapWriterLock::acquire(dir);
  if (exists(dir))
    throw InputError(dir.string() +
                     ": a map already exists there (use --append to add a traversal)");
  // A recording killed before its first node left this folder: reuse it.
  if (isUnfinished(dir)) clearUnfinishedLocked(dir);
  const fs::path tmp = dir / (std::string(kDatabaseFile) + ".new");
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
  fs::rename(tmp, dir / kDatabaseFile, ec);
  if (ec) failWrite(ec.value(), dir / kDatabaseFile);
  MapStore store = openLocked(dir, OpenOptions{Access::kWrite, false, false}, std::move(lock));
  store.loaded_revision_ = 0;
  return store;
}

MapStore MapStore::open(const fs::path& dir, OpenOptions options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    if (ec && ec != std::errc::no_such_file_or_directory)
      throw InputError(dir.string().substr(0, 200) + ": cannot open the map folder (" +
                       ec.message() + ")");
    throw InputError(dir.string() + ": no such map directory");
  }
  if (!exists(dir)) {
    if (isUnfinished(dir))
      throw InputError(dir.string() +
                       ": an unfinished map (a recording stopped before its first node); `gnm "
                       "map record --out " +
                       dir.string() + "` reuses the folder, `gnm map check " + dir.string() +
                       " --repair` clears it");
    throw InputError(dir.string() + ": not a gnm map (no " + kDatabaseFile + " in it)");
  }
  std::unique_ptr<MapWriterLock> lock;
  if (options.access == Access::kWrite) lock = MapWriterLock::acquire(dir);
  return openLocked(dir, options, std::move(lock));
}

MapStore MapStore::openLocked(const fs::path& dir, OpenOptions options,
                              std::unique_ptr<MapWriterLock> lock) {
  const bool write = options.access == Access::kWrite;
  const fs::path file = dir / kDatabaseFile;
  auto connect = [&] {
    return std::make_unique<SqliteDb>(
        file, write ? SqliteDb::Access::kReadWrite : SqliteDb::Access::kReadOnly);
  };
  MapStore store(dir, connect(), write);
  store.lock_ = std::move(lock);
  if (write && !store.db_->readOnly()) configureConnection(*store.db_, true);
  try {
    store.readMetadata();
  } catch (const SqliteDb::NeedsRecovery&) {
    // A writer killed mid-transaction left a hot journal, which a read-only connection may not
    // roll back. A read-write connection rolls it back on its first read (SQLite locks against
    // any live writer while it does); then read as asked.
    if (::access(dir.c_str(), W_OK) != 0)
      throw InputError(file.string() +
                       ": a writer was killed mid-transaction and its journal needs rolling back, "
                       "but the folder is not writable; make it writable and open the map again");
    {
      SqliteDb recover(file, SqliteDb::Access::kReadWrite);
      recover.exec("SELECT count(*) FROM metadata");
    }
    store.db_ = connect();
    if (write && !store.db_->readOnly()) configureConnection(*store.db_, true);
    store.readMetadata();
  } catch (const InputError&) {
    // A WAL database in a folder nobody may write cannot make its -shm file; read it as an
    // immutable file (no writer can be at work there) or report the first error.
    if (::access(dir.c_str(), W_OK) == 0) throw;
    store.db_ = std::make_unique<SqliteDb>(file, SqliteDb::Access::kImmutable);
    store.readMetadata();
  }
  if (options.quick_check) store.quickCheck();
  // Only a store that can write upgrades; a reader reads the older format as it is.
  if (write && !store.db_->readOnly() && store.metadata_.format_version < kFormatVersion)
    store.upgradeFormat();
  if (options.verify_images) store.verifyImages();
  return store;
}

void MapStore::upgradeFormat() {
  const int from = metadata_.format_version;
  {
    SqliteDb::Transaction tx(*db_);
    // Format 1 -> 2: the edges' pose columns, NULL (unknown) for every edge there is. Only the
    // missing ones are added, so a half-made upgrade (or a rebuilt database whose metadata still
    // says 1) completes.
    const std::set<std::string> have = tableColumns(*db_, "edges");
    for (const auto& [name, type] : kEdgePoseColumns)
      if (!have.count(name))
        db_->exec(std::string("ALTER TABLE edges ADD COLUMN ") + name + " " + type);
    writeMetaValue("format_version", std::to_string(kFormatVersion));
    bumpRevision();
    tx.commit();
  }
  metadata_.format_version = kFormatVersion;
  spdlog::info(
      "{}: upgraded the map from format {} -> {} (edges can carry a relative pose); gnm "
      "older than this one cannot read it any more",
      (dir_ / kDatabaseFile).string(), from, kFormatVersion);
}

void MapStore::quickCheck() const {
  std::string verdict;
  try {
    SqliteStatement q(*db_, "PRAGMA quick_check(1)");
    verdict = q.step() ? q.text(0) : "no answer";
  } catch (const InputError& e) {
    verdict = e.what();
  }
  if (verdict != "ok")
    throw SqliteDb::Damaged((dir_ / kDatabaseFile).string() + ": the map database is damaged (" +
                            verdict.substr(0, 200) + "); `gnm map check " + dir_.string() +
                            " --repair` saves what it can read");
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
      if ((rc & 0xff) == SQLITE_ERROR)  // a schema SQLite cannot read: "unsupported file format"
        throw SqliteDb::Damaged(file + ": not a map database this SQLite can read (" +
                                excerpt(msg) + ")");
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
    metadata_.revision = kv.count("revision") ? revisionValue(kv["revision"], file) : 0;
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
      loaded_revision_ = q.step() ? revisionValue(q.text(0), dir_ / kDatabaseFile) : 0;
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
    const bool posed = hasEdgePose(*db_);
    SqliteStatement edges(*db_,
                          std::string("SELECT source, target, distance, kind, model") +
                              (posed ? ", pose_x, pose_y, pose_yaw, pose_sd_xy, pose_sd_yaw" : "") +
                              " FROM edges");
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
      if (posed && !edges.isNull(5))
        e.pose = EdgePose{Pose2(edges.real(5), edges.real(6), edges.real(7)), edges.real(8),
                          edges.real(9)};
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
  const std::int64_t current = q.step() ? revisionValue(q.text(0), dir_ / kDatabaseFile) : 0;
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
  SqliteStatement q(*db_,
                    "SELECT max(coalesce((SELECT max(id) + 1 FROM nodes), 0), "
                    "coalesce((SELECT CAST(value AS INTEGER) FROM metadata WHERE key = ?), 0))");
  q.bind(1, std::string(kNextNodeIdKey));
  return q.step() ? q.int64(0) : 0;
}

std::string MapStore::writeImage(NodeId id, const cv::Mat& image) {
  requireWritable();
  const std::vector<unsigned char> png = encodePng(image);
  const std::string name = imageName(id);
  const fs::path final_path = dir_ / name;
  if (!writeNoReplace(final_path.string() + ".tmp", final_path, png))
    throw InputError(final_path.string() + ": already exists; an image is never written over");
  return name;
}

NodeId MapStore::appendNode(MapNode node, const cv::Mat& image,
                            const std::optional<MapEdge>& edge_in) {
  requireWritable();
  const std::vector<unsigned char> png = encodePng(image);  // outside the write lock
  fs::path written;
  try {
    SqliteDb::Transaction tx(*db_);
    // The id, and so the image's name, is decided under the database's write lock.
    node.id = nextNodeId();
    SqliteStatement used(*db_, "SELECT 1 FROM nodes WHERE image = ?");
    for (int attempt = 0;; ++attempt) {
      if (attempt >= kMaxNameAttempts)
        throw std::runtime_error(dir_.string() + ": no free image name for node " +
                                 std::to_string(node.id));
      node.image = imageName(node.id, attempt);
      used.bind(1, node.image);
      const bool taken = used.step();
      used.reset();
      if (taken) continue;
      const fs::path final_path = dir_ / node.image;
      if (writeNoReplace(final_path.string() + ".tmp", final_path, png)) {
        written = final_path;
        break;
      }
    }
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
      SqliteStatement e(*db_, kInsertEdge);
      bindEdge(e, *edge_in, node.id);
      e.run();
    }
    writeMetaValue(kNextNodeIdKey, std::to_string(node.id + 1));
    bumpRevision();
    tx.commit();
  } catch (...) {
    // The row never became part of the map: neither does its image.
    if (!written.empty()) ::unlink(written.c_str());
    throw;
  }
  return node.id;
}

void MapStore::save(const TopoMap& map) {
  requireWritable();
  if (loaded_revision_ < 0) throw std::logic_error("MapStore::save() before load()");
  std::vector<std::string> doomed_images;
  {
    SqliteDb::Transaction tx(*db_);
    const NodeId next_id_before = nextNodeId();
    {
      SqliteStatement q(*db_, "SELECT value FROM metadata WHERE key = 'revision'");
      const std::int64_t current = q.step() ? revisionValue(q.text(0), dir_ / kDatabaseFile) : 0;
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
    SqliteStatement edge(*db_, kInsertEdge);
    for (const auto& [key, e] : map.edges()) {
      bindEdge(edge, e, e.to);
      edge.run();
    }
    // Traversals the map uses but the table lacks (nodes built in memory) get a row.
    SqliteStatement trav(*db_,
                         "INSERT OR IGNORE INTO traversals (id, robot, started, source) "
                         "VALUES (?, ?, ?, 'edit')");
    for (int t : map.traversals()) trav.bind(1, t).bind(2, metadata_.robot).bind(3, utcNow()).run();
    // Ids of nodes removed here are never handed out again (their images may still be going).
    const NodeId next =
        std::max(next_id_before, map.nodes().empty() ? 0 : map.nodes().rbegin()->first + 1);
    writeMetaValue(kNextNodeIdKey, std::to_string(next));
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
