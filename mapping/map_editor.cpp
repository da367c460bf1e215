#include "mapping/map_editor.h"

#include <algorithm>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <ostream>
#include <sstream>

#include "core/errors.h"
#include "mapping/linker.h"
#include "mapping/node_embeddings.h"
#include "mapping/path_explanation.h"
#include "mapping/planner.h"
#include "mapping/pruner.h"

namespace gnm {
namespace {

// `list` prints at most this many rows unless told `all`.
constexpr std::size_t kListRows = 40;

double parseNumber(const std::string& text, const std::string& what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  throw InputError(what + ": expected a number, got '" + text + "'");
}

void need(const std::vector<std::string>& args, std::size_t n, const std::string& usage) {
  if (args.size() != n) throw InputError("usage: " + usage);
}

std::string pose(const MapNode& n) {
  if (!n.odometry) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << n.odometry->x() << "," << n.odometry->y() << ","
    << n.odometry->yaw();
  return s.str();
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string edgeLine(const MapEdge& e) {
  std::ostringstream s;
  s << e.from << " -> " << e.to << "  " << std::fixed << std::setprecision(2) << e.distance << "  "
    << toString(e.kind);
  if (!e.model.empty()) s << "  " << e.model;
  if (e.pose) {
    // Where `to` stands in `from`'s frame (x,y,yaw as a node's odometry), then its sd.
    const Pose2& p = e.pose->to_in_from;
    s << "  pose " << p.x() << "," << p.y() << "," << p.yaw() << " sd " << e.pose->sd_xy << ","
      << e.pose->sd_yaw;
  }
  return s.str();
}

}  // namespace

const std::vector<std::string>& MapEditor::commandNames() {
  static const std::vector<std::string> names = {"add",  "delete", "help", "info",   "link", "list",
                                                 "lock", "name",   "plan", "prune",  "quit", "save",
                                                 "show", "tag",    "undo", "unlock", "untag"};
  return names;
}

MapEditor::MapEditor(MapStore& store, std::ostream& out, Hooks hooks)
    : store_(store),
      out_(out),
      hooks_(std::move(hooks)),
      map_(store.load()),
      images_(store.dir()) {}

MapEditor::~MapEditor() = default;

std::vector<std::string> MapEditor::tokenize(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool in_token = false;
  char quote = 0;
  for (char c : line) {
    if (quote) {
      if (c == quote)
        quote = 0;
      else
        cur += c;
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
      in_token = true;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      if (in_token) out.push_back(cur);
      cur.clear();
      in_token = false;
    } else {
      cur += c;
      in_token = true;
    }
  }
  if (quote) throw InputError("unterminated quote in: " + line);
  if (in_token) out.push_back(cur);
  return out;
}

std::vector<std::string> MapEditor::splitScript(const std::string& script) {
  std::vector<std::string> out;
  std::string cur;
  char quote = 0;
  for (char c : script) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == ';' || c == '\n') {
      out.push_back(cur);
      cur.clear();
      continue;
    }
    cur += c;
  }
  out.push_back(cur);
  return out;
}

void MapEditor::requireWritable() const { store_.requireWritable(); }

void MapEditor::snapshot(const std::string& what) {
  undo_.push_back({map_, what});
  if (undo_.size() > kUndoDepth) undo_.erase(undo_.begin());
}

DistanceModel& MapEditor::model() {
  if (!hooks_.model)
    throw InputError(
        "this command needs a model: start the editor with `gnm map edit MAP --model M.yaml`");
  return hooks_.model();
}

bool MapEditor::executeScript(const std::string& script) {
  for (const std::string& line : splitScript(script))
    if (!execute(line)) return false;
  return true;
}

bool MapEditor::execute(const std::string& line) {
  std::vector<std::string> t = tokenize(line);
  if (t.empty() || t[0][0] == '#') return true;
  const std::string cmd = t[0];
  const std::vector<std::string> args(t.begin() + 1, t.end());
  const std::string text = line.substr(line.find_first_not_of(" \t"));

  if (cmd == "help" || cmd == "?") {
    cmdHelp();
  } else if (cmd == "info") {
    cmdInfo();
  } else if (cmd == "list" || cmd == "ls") {
    cmdList(args);
  } else if (cmd == "show") {
    cmdShow(args);
  } else if (cmd == "plan") {
    cmdPlan(args);
  } else if (cmd == "name") {
    need(args, 2, "name NODE NAME   (NAME - clears it)");
    requireWritable();
    const NodeId id = map_.resolve(args[0]);
    TopoMap before = map_;
    map_.setName(id, args[1] == "-" ? "" : args[1]);
    undo_.push_back({std::move(before), text});
    dirty_ = true;
    out_ << "node " << id << (args[1] == "-" ? " unnamed" : " named " + args[1]) << "\n";
  } else if (cmd == "tag" || cmd == "untag") {
    need(args, 2, cmd + " NODE TAG");
    requireWritable();
    const NodeId id = map_.resolve(args[0]);
    TopoMap before = map_;
    if (cmd == "tag")
      map_.addTag(id, args[1]);
    else
      map_.removeTag(id, args[1]);
    undo_.push_back({std::move(before), text});
    dirty_ = true;
    out_ << "node " << id << " tags: " << join(map_.node(id).tags, ", ") << "\n";
  } else if (cmd == "delete" || cmd == "rm") {
    if (args.size() == 2 && args[0] == "node") {
      requireWritable();
      const NodeId id = map_.resolve(args[1]);
      const std::size_t touching = map_.outEdges(id).size() + map_.inEdges(id).size();
      snapshot(text);
      map_.removeNode(id);
      dirty_ = true;
      out_ << "deleted node " << id << " and its " << touching << " edges\n";
    } else if (args.size() == 3 && args[0] == "edge") {
      requireWritable();
      const NodeId a = map_.resolve(args[1]), b = map_.resolve(args[2]);
      map_.edge(a, b);
      snapshot(text);
      map_.removeEdge(a, b);
      dirty_ = true;
      out_ << "deleted edge " << a << " -> " << b << "\n";
    } else {
      throw InputError("usage: delete node N | delete edge A B");
    }
  } else if (cmd == "add") {
    if (args.size() != 4 || args[0] != "edge")
      throw InputError("usage: add edge A B DISTANCE   (a manual edge, A to B)");
    requireWritable();
    const NodeId a = map_.resolve(args[1]), b = map_.resolve(args[2]);
    const double d = parseNumber(args[3], "distance");
    if (map_.hasEdge(a, b))
      throw InputError("edge " + std::to_string(a) + " -> " + std::to_string(b) +
                       " exists already (delete it first)");
    TopoMap before = map_;
    map_.addEdge({a, b, d, EdgeKind::kManual, ""});
    undo_.push_back({std::move(before), text});
    dirty_ = true;
    out_ << "added edge " << edgeLine(map_.edge(a, b)) << "\n";
  } else if (cmd == "prune") {
    cmdPrune(args);
  } else if (cmd == "link") {
    cmdLink(args);
  } else if (cmd == "undo") {
    if (undo_.empty()) throw InputError("nothing to undo");
    map_ = std::move(undo_.back().map);
    out_ << "undid: " << undo_.back().what << "\n";
    undo_.pop_back();
    dirty_ = true;
  } else if (cmd == "save") {
    requireWritable();
    store_.save(map_);
    dirty_ = false;
    undo_.clear();  // deleted nodes' images are gone from disk now
    out_ << "saved " << map_.nodeCount() << " nodes, " << map_.edgeCount() << " edges\n";
  } else if (cmd == "lock" || cmd == "unlock") {
    if (dirty_) throw InputError("unsaved changes: `save` them before " + cmd);
    store_.setLocked(cmd == "lock");
    out_ << (cmd == "lock" ? "locked: edits are refused until `unlock`\n" : "unlocked\n");
  } else if (cmd == "quit" || cmd == "exit" || cmd == "q") {
    if (dirty_) throw InputError("unsaved changes: `save` first, or `quit!` to discard them");
    return false;
  } else if (cmd == "quit!" || cmd == "q!") {
    return false;
  } else {
    throw InputError("unknown command '" + cmd + "' (try `help`)");
  }
  return true;
}

void MapEditor::cmdHelp() {
  out_ << "commands (NODE is an id or a name):\n"
          "  info                          the map's metadata and counts\n"
          "  list [nodes|named|edges [NODE]] [all]\n"
          "  show NODE [--png FILE]        a node, its edges and its image\n"
          "  name NODE NAME | name NODE -  name a node (- clears)\n"
          "  tag NODE TAG | untag NODE TAG\n"
          "  delete node NODE | delete edge A B\n"
          "  add edge A B DISTANCE         a manual edge from A to B\n"
          "  prune [THRESHOLD]             drop redundant nodes (needs --model)\n"
          "  link [THRESHOLD]              add model-scored edges (needs --model)\n"
          "  plan A B                      the route Dijkstra picks\n"
          "  undo | save | lock | unlock | quit | quit!\n";
}

void MapEditor::cmdInfo() {
  const MapMetadata& m = store_.metadata();
  std::size_t named = 0;
  for (const auto& [id, n] : map_.nodes()) named += n.name.empty() ? 0 : 1;
  out_ << store_.dir().string() << "\n  format " << m.format_version << ", robot "
       << (m.robot.empty() ? "-" : m.robot) << ", model " << (m.model.empty() ? "-" : m.model)
       << ", created " << m.created << "\n  " << map_.nodeCount() << " nodes (" << named
       << " named), " << map_.edgeCount() << " edges, " << map_.traversals().size()
       << " traversals, " << map_.components().size() << " components"
       << (dirty_ ? ", unsaved changes" : "") << "\n";
  const std::string ro = store_.readOnlyReason();
  if (!ro.empty()) out_ << "  read-only: " << ro << "\n";
}

void MapEditor::printNode(const MapNode& n) {
  out_ << std::setw(6) << n.id << "  t" << n.traversal << "  " << std::fixed << std::setprecision(2)
       << std::setw(8) << n.time << "s  " << std::setw(18) << pose(n) << "  out "
       << map_.outEdges(n.id).size() << " in " << map_.inEdges(n.id).size();
  if (!n.name.empty()) out_ << "  name " << n.name;
  if (!n.tags.empty()) out_ << "  tags " << join(n.tags, ",");
  out_ << "\n";
}

void MapEditor::cmdList(const std::vector<std::string>& args) {
  std::vector<std::string> a = args;
  const bool all = std::find(a.begin(), a.end(), "all") != a.end();
  a.erase(std::remove(a.begin(), a.end(), "all"), a.end());
  const std::string what = a.empty() ? "nodes" : a[0];
  std::size_t shown = 0, total = 0;
  if (what == "nodes" || what == "named") {
    for (const auto& [id, n] : map_.nodes()) {
      if (what == "named" && n.name.empty()) continue;
      ++total;
      if (all || shown < kListRows) {
        printNode(n);
        ++shown;
      }
    }
  } else if (what == "edges") {
    std::vector<const MapEdge*> edges;
    if (a.size() >= 2) {
      const NodeId id = map_.resolve(a[1]);
      edges = map_.outEdges(id);
      for (const MapEdge* e : map_.inEdges(id)) edges.push_back(e);
    } else {
      for (const auto& [key, e] : map_.edges()) edges.push_back(&e);
    }
    for (const MapEdge* e : edges) {
      ++total;
      if (all || shown < kListRows) {
        out_ << "  " << edgeLine(*e) << "\n";
        ++shown;
      }
    }
  } else {
    throw InputError("usage: list [nodes|named|edges [NODE]] [all]");
  }
  if (shown < total) out_ << "  ... " << total - shown << " more (`list " << what << " all`)\n";
  if (total == 0) out_ << "  (none)\n";
}

void MapEditor::cmdShow(const std::vector<std::string>& args) {
  if (args.size() != 1 && !(args.size() == 3 && args[1] == "--png"))
    throw InputError("usage: show NODE [--png FILE]");
  const MapNode& n = map_.node(map_.resolve(args[0]));
  printNode(n);
  out_ << "  image " << n.image << "\n";
  for (const MapEdge* e : map_.outEdges(n.id)) out_ << "  out " << edgeLine(*e) << "\n";
  for (const MapEdge* e : map_.inEdges(n.id)) out_ << "  in  " << edgeLine(*e) << "\n";
  const cv::Mat image = images_.get(n);
  if (args.size() == 3) {
    if (!cv::imwrite(args[2], image)) throw InputError(args[2] + ": cannot write a PNG there");
    out_ << "  wrote " << args[2] << " (" << image.cols << "x" << image.rows << ")\n";
  } else if (hooks_.show_image) {
    hooks_.show_image(image, out_);
  }
}

void MapEditor::cmdPlan(const std::vector<std::string>& args) {
  need(args, 2, "plan A B");
  const NodeId a = map_.resolve(args[0]), b = map_.resolve(args[1]);
  const auto path = Planner(map_).plan(a, b);
  if (!path) {
    out_ << explainNoPath(map_, a, b) << "\n";
    return;
  }
  out_ << "path " << a << " -> " << b << ": " << path->nodes.size() << " nodes, cost " << std::fixed
       << std::setprecision(2) << path->cost << "\n";
  for (const auto& e : path->edges) out_ << "  " << edgeLine(e) << "\n";
}

void MapEditor::cmdPrune(const std::vector<std::string>& args) {
  if (args.size() > 1) throw InputError("usage: prune [THRESHOLD]");
  requireWritable();
  PrunerOptions opt;
  if (!args.empty()) opt.threshold = parseNumber(args[0], "threshold");
  if (!(opt.threshold > 0)) throw InputError("threshold: expected a number > 0");
  DistanceModel& m = model();
  TopoMap before = map_;
  const PruneReport r = Pruner(m, images_, opt).prune(map_);
  if (!r.removed.empty()) {
    undo_.push_back({std::move(before), "prune"});
    dirty_ = true;
  }
  out_ << "pruned " << r.removed.size() << " nodes, added " << r.added.size()
       << " reconnecting edges (" << r.model_calls << " model calls)";
  if (!r.kept_named.empty()) out_ << "; kept " << r.kept_named.size() << " named";
  out_ << "\n";
}

void MapEditor::cmdLink(const std::vector<std::string>& args) {
  if (args.size() > 1) throw InputError("usage: link [THRESHOLD]");
  requireWritable();
  LinkerOptions opt;
  if (!args.empty()) opt.threshold = parseNumber(args[0], "threshold");
  if (!(opt.threshold > 0)) throw InputError("threshold: expected a number > 0");
  DistanceModel& m = model();
  NodeEmbeddings embeddings(m, map_, images_);
  embeddings.preload(store_.loadEmbeddings(m.name()));
  TopoMap before = map_;
  const LinkReport r = Linker(m, images_, opt).link(map_, embeddings);
  if (r.embeddings_computed) store_.saveEmbeddings(m.name(), embeddings.all());
  if (!r.added.empty()) {
    undo_.push_back({std::move(before), "link"});
    dirty_ = true;
  }
  out_ << "linked " << r.added.size() << " edges from " << r.candidate_pairs << " candidate pairs ("
       << r.scored << " directions scored, " << r.model_calls << " model calls)\n";
}

std::vector<std::string> MapEditor::complete(const std::string& line) const {
  std::vector<std::string> words;
  try {
    words = tokenize(line);
  } catch (const InputError&) {
    return {};
  }
  const bool fresh = line.empty() || std::isspace(static_cast<unsigned char>(line.back()));
  const std::string prefix = fresh || words.empty() ? "" : words.back();
  const std::size_t position = fresh ? words.size() : words.size() - 1;
  std::vector<std::string> pool;
  if (position == 0) {
    pool = commandNames();
  } else {
    const std::string& cmd = words[0];
    if ((cmd == "delete" || cmd == "rm") && position == 1) {
      pool = {"node", "edge"};
    } else if (cmd == "add" && position == 1) {
      pool = {"edge"};
    } else if (cmd == "list" && position == 1) {
      pool = {"nodes", "named", "edges", "all"};
    } else if (cmd == "show" && position == 2) {
      pool = {"--png"};
    } else {
      for (const auto& [id, n] : map_.nodes())
        if (!n.name.empty()) pool.push_back(n.name);
      if (!prefix.empty() && std::isdigit(static_cast<unsigned char>(prefix[0])))
        for (const auto& [id, n] : map_.nodes()) pool.push_back(std::to_string(id));
    }
  }
  std::vector<std::string> out;
  for (const auto& p : pool)
    if (p.compare(0, prefix.size(), prefix) == 0) out.push_back(p);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace gnm
