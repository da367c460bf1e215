#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mapping/map_edge.h"
#include "mapping/map_lock.h"
#include "mapping/map_node.h"
#include "mapping/topo_map.h"

namespace gnm {

class SqliteDb;

// What graph.sqlite's metadata table says about the map.
struct MapMetadata {
  int format_version = 0;
  std::string robot;    // the robot that recorded it (the last traversal's, when several)
  std::string model;    // the model that last scored edges (recording, prune, link); may be empty
  std::string created;  // ISO 8601 UTC
  std::string gnm_version;
  bool locked = false;        // a locked map refuses edits until unlocked
  std::int64_t revision = 0;  // incremented by every write transaction
};

struct TraversalInfo {
  int id = 0;
  std::string robot;
  std::string started;  // ISO 8601 UTC
  std::string source;   // "record" or "import"
};

// The on-disk map: a directory with graph.sqlite (metadata, traversals, nodes, tags, edges,
// embeddings) and images/NNNNNN.png at capture resolution.
//
// Every write is one transaction. The database runs in WAL mode, so readers can open a map while
// it is being recorded. One writer at a time: opening for writing (and create()) takes the map's
// MapWriterLock for the store's whole life, and a second writer is refused naming the first.
// A recorded frame gets its node id inside the write transaction that inserts its row (ids are
// never reused: metadata.next_node_id), its image is written as images/ID.png.tmp and moved to a
// name no file has (never over another file), and only then is the row inserted, so a process
// killed at any point leaves a map that opens and loses at most the frame in flight (a stray .tmp
// file or an unreferenced image, which `map check` reports). A failed write removes its files.
//
// Every open runs SQLite's quick_check (OpenOptions::quick_check), so a damaged database is an
// InputError naming the map before anything uses it; a hot journal left by a killed writer is
// rolled back on open. A folder left by a create() killed before the database appeared
// (images/, graph.sqlite.new) is an "unfinished map": open() says so, create() reuses it.
//
// A map is read-only when its files cannot be written or when it is locked (metadata); every
// write then throws InputError saying which. Errors in the database (not a database, malformed,
// a newer format version) are InputError naming the file.
class MapStore {
 public:
  // 2: edges carry an optional relative pose (MapEdge::pose). Opening a format-1 map for writing
  // upgrades it in place, in one transaction (its edges get no pose); opening it for reading
  // reads it as it is.
  static constexpr int kFormatVersion = 2;
  static constexpr const char* kDatabaseFile = "graph.sqlite";
  static constexpr const char* kImagesDir = "images";

  enum class Access { kRead, kWrite };
  struct OpenOptions {
    Access access = Access::kRead;
    // Check that every node's image file exists (InputError naming the first missing one).
    bool verify_images = true;
    // PRAGMA quick_check on open (InputError naming the map when it fails).
    bool quick_check = true;
  };

  // A new, empty map in `dir` (created; it must not exist or be an empty folder).
  static MapStore create(const std::filesystem::path& dir, const std::string& robot,
                         const std::string& model = "");
  static MapStore open(const std::filesystem::path& dir, OpenOptions options);
  static MapStore open(const std::filesystem::path& dir, Access access = Access::kRead) {
    return open(dir, OpenOptions{access, true, true});
  }
  static bool exists(const std::filesystem::path& dir);
  // A folder left by a create() that was killed before its database appeared: no graph.sqlite,
  // only images/ (empty, or partial .tmp files), graph.sqlite.new and its journal, writer.lock.
  static bool isUnfinished(const std::filesystem::path& dir);
  // Removes what such a folder holds (not the folder); returns the number of entries removed.
  // Takes the writer lock; throws InputError when `dir` is not an unfinished map.
  static std::size_t clearUnfinished(const std::filesystem::path& dir);

  MapStore(MapStore&&) noexcept;
  MapStore& operator=(MapStore&&) noexcept;
  ~MapStore();

  const std::filesystem::path& dir() const { return dir_; }
  const MapMetadata& metadata() const { return metadata_; }
  std::vector<TraversalInfo> traversals() const;

  // Why writes are refused, empty when they are not.
  std::string readOnlyReason() const;
  bool writable() const { return readOnlyReason().empty(); }
  // Throws InputError("MAP: the map is read-only (...)") unless writable.
  void requireWritable() const;

  // Everything, in memory. Remembers the revision, so save() can tell if someone wrote since.
  TopoMap load();

  // ---- recording (append-only, safe alongside readers)
  int beginTraversal(const std::string& robot, const std::string& source);
  // Appends one recorded node: in one write transaction, allocates its id (node.id is ignored),
  // writes `image` under a name no other file has, inserts the row and, if given, the edge into
  // it (edge_in->to is set to the new id). Returns the id. On any failure the transaction rolls
  // back and the image file is removed, so the map is as before.
  NodeId appendNode(MapNode node, const cv::Mat& image,
                    const std::optional<MapEdge>& edge_in = std::nullopt);
  // For bulk writes followed by save() (import): writes the image as images/ID.png via a .tmp
  // name and returns its relative name; never replaces an existing file (InputError).
  std::string writeImage(NodeId id, const cv::Mat& image);
  // The id the next appended node gets (ids are never reused).
  NodeId nextNodeId() const;

  // ---- whole-map edits
  // Makes the database hold exactly `map` in one transaction; nodes that are gone lose their rows
  // (and embeddings) and, after the commit, their image files. Throws InputError when the map was
  // written by someone else since load() (another process recording or editing it).
  void save(const TopoMap& map);
  void setModel(const std::string& model);
  // Locks or unlocks the map (the one write a locked map accepts).
  void setLocked(bool locked);

  // ---- observation embeddings cached per model (for the linker and relocalisation)
  std::map<NodeId, std::vector<float>> loadEmbeddings(const std::string& model) const;
  void saveEmbeddings(const std::string& model, const std::map<NodeId, std::vector<float>>& e);

  SqliteDb& database() { return *db_; }
  // The CREATE statements of a map database of kFormatVersion (for a repair that rebuilds one).
  static const char* schemaSql();

 private:
  MapStore(std::filesystem::path dir, std::unique_ptr<SqliteDb> db, bool write_access);
  static MapStore openLocked(const std::filesystem::path& dir, OpenOptions options,
                             std::unique_ptr<MapWriterLock> lock);
  void quickCheck() const;
  static std::size_t clearUnfinishedLocked(const std::filesystem::path& dir);
  void readMetadata();
  // Brings an older format up to kFormatVersion in one write transaction and says so (log).
  void upgradeFormat();
  void writeMetaValue(const std::string& key, const std::string& value);
  void bumpRevision();
  void verifyImages() const;

  std::filesystem::path dir_;
  std::unique_ptr<MapWriterLock> lock_;  // held by a store opened for writing
  std::unique_ptr<SqliteDb> db_;
  bool write_access_ = false;
  MapMetadata metadata_;
  std::int64_t loaded_revision_ = -1;
};

// The current UTC time as ISO 8601 ("2024-05-01T12:00:00Z").
std::string utcNow();

}  // namespace gnm
