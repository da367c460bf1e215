#include "mapping/map_checker.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "core/errors.h"
#include "mapping/map_store.h"
#include "mapping/sqlite_db.h"
#include "mapping/sqlite_statement.h"
#include "mapping/topo_map.h"

namespace gnm {
namespace fs = std::filesystem;

namespace {

const unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

std::string imageProblem(const fs::path& file) {
  if (!fs::exists(file)) return "missing";
  std::ifstream f(file, std::ios::binary);
  unsigned char head[8] = {};
  f.read(reinterpret_cast<char*>(head), 8);
  if (f.gcount() != 8 || !std::equal(head, head + 8, kPngSignature)) return "not a PNG";
  return "";
}

}  // namespace

bool MapCheckReport::clean() const {
  return readable && integrity == "ok" && bad_images.empty() && dangling_edges.empty() &&
         dangling_tags == 0 && dangling_embeddings == 0 && partial_images.empty();
}

std::string MapCheckReport::summary() const {
  std::ostringstream s;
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
  if (repaired)
    s << "; repaired: " << rows_removed << " rows and " << files_removed << " files removed";
  return s.str();
}

MapCheckReport checkMap(const fs::path& dir, bool repair) {
  MapCheckReport r;
  try {
    MapStore store = MapStore::open(
        dir,
        MapStore::OpenOptions{repair ? MapStore::Access::kWrite : MapStore::Access::kRead, false});
    if (repair) store.requireWritable();
    r.format_version = store.metadata().format_version;
    SqliteDb& db = store.database();
    {
      SqliteStatement q(db, "PRAGMA quick_check");
      r.integrity = q.step() ? q.text(0) : "no answer";
    }
    std::set<NodeId> ids;
    std::set<std::string> referenced;
    {
      SqliteStatement q(db, "SELECT id, image FROM nodes ORDER BY id");
      while (q.step()) {
        const NodeId id = q.int64(0);
        const std::string image = q.text(1);
        ids.insert(id);
        referenced.insert(image);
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
    {
      SqliteStatement q(db, "SELECT source, target, distance, kind FROM edges");
      while (q.step()) {
        const NodeId a = q.int64(0), b = q.int64(1);
        ++r.edges;
        if (gone(a) || gone(b)) {
          r.dangling_edges.emplace_back(a, b);
          continue;
        }
        if (graph.hasNode(a) && graph.hasNode(b) && a != b)
          graph.addEdge({a, b, std::max(0.0, q.real(2)), EdgeKind::kTemporal, ""});
      }
    }
    {
      SqliteStatement q(db, "SELECT count(*) FROM tags WHERE node NOT IN (SELECT id FROM nodes)");
      r.dangling_tags = q.step() ? static_cast<std::size_t>(q.int64(0)) : 0;
      SqliteStatement e(db,
                        "SELECT count(*) FROM embeddings WHERE node NOT IN (SELECT id FROM nodes)");
      r.dangling_embeddings = e.step() ? static_cast<std::size_t>(e.int64(0)) : 0;
    }
    r.components = graph.components().size();
    if (fs::is_directory(dir / MapStore::kImagesDir)) {
      for (const auto& entry : fs::directory_iterator(dir / MapStore::kImagesDir)) {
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

    if (repair && !r.clean()) {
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
      for (const auto& rel : r.partial_images) {
        std::error_code ec;
        if (fs::remove(dir / rel, ec)) ++r.files_removed;
      }
      r.rows_removed = removed;
      r.repaired = true;
    }
  } catch (const InputError& e) {
    r.readable = false;
    r.problem = e.what();
  }
  return r;
}

}  // namespace gnm
