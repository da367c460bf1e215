// gnm map ...: info, check, show, import, export, prune, link; and the table of every map
// subcommand (record and edit have files of their own).
#include "cli/map_commands.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "app/image_file.h"
#include "app/map_building.h"
#include "cli/command_context.h"
#include "cli/command_options.h"
#include "core/errors.h"
#include "core/json_writer.h"
#include "mapping/linker.h"
#include "mapping/map_checker.h"
#include "mapping/map_renderer.h"
#include "mapping/map_store.h"
#include "mapping/path_explanation.h"
#include "mapping/planner.h"
#include "mapping/pruner.h"
#include "mapping/topomap_folder.h"
#include "policy/gnm_model.h"

namespace gnm::cli {
namespace {
namespace fs = std::filesystem;

// ---- shared helpers

// A progress bar on stderr for work over a second, when stderr is a terminal.
class Progress {
 public:
  explicit Progress(std::string what) : what_(std::move(what)), tty_(isatty(STDERR_FILENO)) {}
  ~Progress() { done(); }
  void operator()(std::size_t done, std::size_t total, const std::string& stage = "") {
    if (!tty_ || total == 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * done / total);
    std::fprintf(stderr, "\r%s %s [%s%s] %zu/%zu", what_.c_str(), stage.c_str(),
                 std::string(filled, '#').c_str(), std::string(kWidth - filled, ' ').c_str(), done,
                 total);
    drawn_ = true;
  }
  void done() {
    if (drawn_) std::fprintf(stderr, "\r\x1b[K");
    drawn_ = false;
  }

 private:
  std::string what_;
  bool tty_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace

std::unique_ptr<GnmModel> loadMapModel(const std::string& path) {
  if (path.empty()) throw InputError("--model: give a model bundle (NAME.yaml)");
  return GnmModel::load(path);
}

double secondsSince(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// A map directory argument: the path as given, checked to exist.
CLI::Option* addMapArg(CLI::App* cmd, std::string& target) {
  return cmd->add_option("map", target, "The map directory")->required();
}

namespace {

// ---- gnm map info

void writeInfoJson(JsonWriter& j, MapStore& store, const TopoMap& map) {
  const MapMetadata& m = store.metadata();
  std::map<std::string, std::size_t> kinds{{"temporal", 0}, {"linked", 0}, {"manual", 0}};
  for (const auto& [key, e] : map.edges()) ++kinds[toString(e.kind)];
  std::size_t named = 0;
  for (const auto& [id, n] : map.nodes()) named += n.name.empty() ? 0 : 1;
  j.beginObject().field("map", store.dir().string()).field("format_version", m.format_version);
  j.field("robot", m.robot).field("model", m.model).field("created", m.created);
  j.field("gnm_version", m.gnm_version).field("locked", m.locked);
  j.field("nodes", static_cast<long long>(map.nodeCount()));
  j.field("named", static_cast<long long>(named));
  j.field("edges", static_cast<long long>(map.edgeCount()));
  j.key("edge_kinds").beginObject();
  for (const auto& [k, v] : kinds) j.field(k, static_cast<long long>(v));
  j.endObject();
  j.field("components", static_cast<long long>(map.components().size()));
  j.key("traversals").beginArray();
  std::map<int, TraversalInfo> info;
  for (const auto& t : store.traversals()) info[t.id] = t;
  for (int t : map.traversals()) {
    const auto nodes = map.traversalNodes(t);
    j.beginObject().field("id", t).field("nodes", static_cast<long long>(nodes.size()));
    j.field("robot", info[t].robot)
        .field("started", info[t].started)
        .field("source", info[t].source);
    j.field("duration", map.node(nodes.back()).time - map.node(nodes.front()).time);
    j.endObject();
  }
  j.endArray().endObject();
}

void printInfo(std::ostream& out, MapStore& store, const TopoMap& map) {
  const MapMetadata& m = store.metadata();
  std::map<EdgeKind, std::size_t> kinds;
  for (const auto& [key, e] : map.edges()) ++kinds[e.kind];
  std::size_t named = 0;
  for (const auto& [id, n] : map.nodes()) named += n.name.empty() ? 0 : 1;
  out << store.dir().string() << "\n"
      << "  format      " << m.format_version << " (gnm " << m.gnm_version << ")\n"
      << "  created     " << m.created << "\n"
      << "  robot       " << (m.robot.empty() ? "-" : m.robot) << "\n"
      << "  model       " << (m.model.empty() ? "-" : m.model) << "\n"
      << "  nodes       " << map.nodeCount() << " (" << named << " named)\n"
      << "  edges       " << map.edgeCount() << " (" << kinds[EdgeKind::kTemporal] << " temporal, "
      << kinds[EdgeKind::kLinked] << " linked, " << kinds[EdgeKind::kManual] << " manual)\n"
      << "  components  " << map.components().size() << "\n";
  if (m.locked) out << "  locked      yes (`gnm map edit MAP -c unlock`)\n";
  std::map<int, TraversalInfo> info;
  for (const auto& t : store.traversals()) info[t.id] = t;
  for (int t : map.traversals()) {
    const auto nodes = map.traversalNodes(t);
    out << "  traversal " << t << ": " << nodes.size() << " nodes over " << std::fixed
        << std::setprecision(1) << map.node(nodes.back()).time - map.node(nodes.front()).time
        << " s, " << (info[t].robot.empty() ? "-" : info[t].robot) << ", " << info[t].source << " "
        << info[t].started << "\n";
  }
}

// gnm map info
void addInfoCommand(CLI::App* map, CommandContext& ctx) {
  auto* cmd = map->add_subcommand("info", "Metadata, counts and traversals of a map");
  auto dir = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  addMapArg(cmd, *dir);
  addJsonFlag(cmd, *json);
  cmd->callback([&ctx, dir, json] {
    ctx.run = [&ctx, dir, json] {
      MapStore store = MapStore::open(*dir);
      const TopoMap m = store.load();
      if (*json) {
        JsonWriter j;
        writeInfoJson(j, store, m);
        ctx.out << j.str() << "\n";
      } else {
        printInfo(ctx.out, store, m);
      }
      return 0;
    };
  });
}

// gnm map check
void addCheckCommand(CLI::App* map, CommandContext& ctx) {
  auto* cmd = map->add_subcommand(
      "check", "Check a map's database and images; exit 0 clean, 1 problems found, 2 unreadable");
  auto dir = std::make_shared<std::string>();
  auto repair = std::make_shared<bool>(false);
  auto json = std::make_shared<bool>(false);
  addMapArg(cmd, *dir);
  cmd->add_flag("--repair", *repair,
                "Rebuild a damaged database from the rows it can read, drop nodes whose image "
                "is missing or does not decode (reconnecting their neighbours), dangling rows "
                "and partial .tmp images, clear an unfinished map; what it cannot fix goes to "
                "MAP/quarantine/ with a report");
  addJsonFlag(cmd, *json);
  cmd->callback([&ctx, dir, repair, json] {
    ctx.run = [&ctx, dir, repair, json] {
      const MapCheckReport r = checkMap(*dir, *repair);
      if (!r.readable) throw InputError(r.problem);
      if (r.unfinished) {
        if (*json) {
          JsonWriter j;
          j.beginObject().field("map", *dir).field("clean", false).field("unfinished", true);
          j.field("repaired", r.repaired)
              .field("files_removed", static_cast<long long>(r.files_removed))
              .endObject();
          ctx.out << j.str() << "\n";
        } else {
          ctx.out << *dir << ": " << r.summary() << "\n";
          if (!r.repaired)
            ctx.out << "  `gnm map check " << *dir << " --repair` clears it; `gnm map record "
                    << "--out " << *dir << "` reuses it as it is\n";
        }
        return r.repaired ? 0 : 1;
      }
      if (*json) {
        JsonWriter j;
        j.beginObject()
            .field("map", *dir)
            .field("clean", r.clean())
            .field("integrity", r.integrity);
        j.field("format_version", r.format_version).field("nodes", static_cast<long long>(r.nodes));
        j.field("edges", static_cast<long long>(r.edges));
        j.field("components", static_cast<long long>(r.components));
        j.key("bad_images").beginArray();
        for (const auto& [id, why] : r.bad_images)
          j.beginObject()
              .field("node", static_cast<long long>(id))
              .field("problem", why)
              .endObject();
        j.endArray();
        j.key("dangling_edges").beginArray();
        for (const auto& [a, b] : r.dangling_edges)
          j.beginArray()
              .value(static_cast<long long>(a))
              .value(static_cast<long long>(b))
              .endArray();
        j.endArray();
        j.field("dangling_tags", static_cast<long long>(r.dangling_tags));
        j.field("dangling_embeddings", static_cast<long long>(r.dangling_embeddings));
        j.key("partial_images").beginArray();
        for (const auto& f : r.partial_images) j.value(f);
        j.endArray().key("orphan_images").beginArray();
        for (const auto& f : r.orphan_images) j.value(f);
        j.endArray();
        j.field("repaired", r.repaired)
            .field("rows_removed", static_cast<long long>(r.rows_removed));
        j.field("files_removed", static_cast<long long>(r.files_removed));
        j.field("edges_bridged", static_cast<long long>(r.edges_bridged));
        j.key("quarantined").beginArray();
        for (const auto& f : r.quarantined) j.value(f);
        j.endArray().field("salvage", r.salvage).endObject();
        ctx.out << j.str() << "\n";
      } else {
        ctx.out << *dir << ": " << r.summary() << "\n";
        if (r.integrity != "ok") ctx.out << "  database: " << r.integrity << "\n";
        for (const auto& [id, why] : r.bad_images)
          ctx.out << "  node " << id << ": " << why << "\n";
        for (const auto& [a, b] : r.dangling_edges)
          ctx.out << "  edge " << a << " -> " << b << ": names a node that does not exist\n";
        for (const auto& f : r.partial_images)
          ctx.out << "  " << f << ": partial write (a frame in flight)\n";
        for (const auto& f : r.orphan_images)
          ctx.out << "  " << f << ": no node refers to it (kept)\n";
        for (const auto& f : r.quarantined) ctx.out << "  moved to " << f << "\n";
        if (!r.clean() && !r.repaired)
          ctx.out << "  `gnm map check " << *dir << " --repair` "
                  << (r.integrity != "ok" ? "rebuilds the database from what it can read and " : "")
                  << "removes what is broken (bad files go to quarantine/)\n";
      }
      if (r.repaired) {
        const MapCheckReport after = checkMap(*dir, false);
        return after.clean() ? 0 : 1;
      }
      return r.clean() ? 0 : 1;
    };
  });
}

// gnm map show
void addShowCommand(CLI::App* map, CommandContext& ctx) {
  auto* cmd = map->add_subcommand("show", "Draw the graph with thumbnails to a PNG");
  auto dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto opt = std::make_shared<MapRenderOptions>();
  addMapArg(cmd, *dir);
  cmd->add_option("--out", *out, "The PNG file to write")->required();
  cmd->add_option("--width", opt->width, "Picture width in pixels")->capture_default_str();
  cmd->add_option("--thumbnail", opt->thumbnail, "Thumbnail width in pixels (0: none)")
      ->capture_default_str();
  cmd->add_option("--thumbnails", opt->max_thumbnails, "About how many thumbnails")
      ->capture_default_str();
  cmd->callback([&ctx, dir, out, opt] {
    ctx.run = [&ctx, dir, out, opt] {
      MapStore store = MapStore::open(*dir);
      const TopoMap m = store.load();
      NodeImages images(store.dir());
      const cv::Mat picture = renderMap(m, images, *opt);
      app::writeImageFile(*out, picture);
      ctx.out << "wrote " << *out << " (" << picture.cols << "x" << picture.rows << ", "
              << m.nodeCount() << " nodes, " << m.edgeCount() << " edges)\n";
      return 0;
    };
  });
}

// gnm map import
void addImportCommand(CLI::App* map, CommandContext& ctx) {
  auto* cmd = map->add_subcommand(
      "import", "Make a map from the authors' topomap folder (0.png, 1.png, ...)");
  auto src = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto opt = std::make_shared<TopomapImportOptions>();
  cmd->add_option("--topomap", *src, "The folder of 0.png, 1.png, ...")->required();
  cmd->add_option("--out", *out, "The new map directory")->required();
  cmd->add_option("--dt", opt->dt, "Seconds between the saved images")->capture_default_str();
  cmd->add_option("--rate", opt->rate,
                  "Frames per second the model's steps count in (the temporal "
                  "edges get dt * rate steps)")
      ->capture_default_str();
  cmd->add_option("--robot", opt->robot, "The robot that recorded it")->capture_default_str();
  cmd->callback([&ctx, src, out, opt] {
    ctx.run = [&ctx, src, out, opt] {
      const std::size_t n = importTopomap(*src, *out, *opt);
      ctx.out << "imported " << n << " nodes into " << *out << " (one traversal, temporal edges of "
              << opt->dt * opt->rate << " steps, no odometry)\n";
      return 0;
    };
  });
}

// gnm map export
void addExportCommand(CLI::App* map, CommandContext& ctx) {
  auto* cmd = map->add_subcommand(
      "export", "Write a traversal, or a planned route, as the authors' topomap folder");
  auto dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto traversal = std::make_shared<int>(-1);
  auto from = std::make_shared<std::string>();
  auto to = std::make_shared<std::string>();
  addMapArg(cmd, *dir);
  cmd->add_option("--topomap", *out, "The folder to write 0.png, 1.png, ... into (new or empty)")
      ->required();
  auto* t_opt =
      cmd->add_option("--traversal", *traversal, "Which traversal (default: the only one)");
  auto* f_opt =
      cmd->add_option("--from", *from, "Export the planned route from this node (id or name)");
  auto* to_opt = cmd->add_option("--to", *to, "... to this node");
  f_opt->needs(to_opt);
  to_opt->needs(f_opt);
  t_opt->excludes(f_opt);
  cmd->callback([&ctx, dir, out, traversal, from, to] {
    ctx.run = [&ctx, dir, out, traversal, from, to] {
      MapStore store = MapStore::open(*dir);
      const TopoMap m = store.load();
      std::vector<NodeId> nodes;
      std::string what;
      if (!from->empty()) {
        const NodeId a = m.resolve(*from), b = m.resolve(*to);
        const auto path = Planner(m).plan(a, b);
        if (!path) {
          ctx.out << *dir << ": " << explainNoPath(m, a, b) << "\n";
          return 1;
        }
        nodes = path->nodes;
        what = "the route " + std::to_string(a) + " -> " + std::to_string(b);
      } else {
        const auto ts = m.traversals();
        int t = *traversal;
        if (t < 0) {
          if (ts.size() != 1) {
            std::string list;
            for (int x : ts) list += (list.empty() ? "" : ", ") + std::to_string(x);
            throw InputError(*dir + " has " + std::to_string(ts.size()) + " traversals (" + list +
                             "); choose one with --traversal or a route with --from/--to");
          }
          t = ts[0];
        }
        nodes = m.traversalNodes(t);
        if (nodes.empty()) throw InputError(*dir + ": no traversal " + std::to_string(t));
        what = "traversal " + std::to_string(t);
      }
      NodeImages images(store.dir());
      exportTopomap(m, images, nodes, *out);
      ctx.out << "exported " << what << " (" << nodes.size() << " images) to " << *out << "\n";
      return 0;
    };
  });
}

// gnm map prune
void addPruneCommand(CLI::App* map, CommandContext& ctx) {
  auto* cmd = map->add_subcommand(
      "prune", "Drop nodes the model says are redundant, reconnecting their neighbours");
  auto dir = std::make_shared<std::string>();
  auto model_path = std::make_shared<std::string>();
  auto opt = std::make_shared<PrunerOptions>();
  auto dry = std::make_shared<bool>(false);
  auto json = std::make_shared<bool>(false);
  addMapArg(cmd, *dir);
  addModelOption(cmd, *model_path)->required();
  cmd->add_option("--threshold", opt->threshold,
                  "A node goes when every predecessor reaches every successor within this many "
                  "steps")
      ->capture_default_str();
  cmd->add_flag("--dry-run", *dry, "Report what would go; change nothing");
  addJsonFlag(cmd, *json);
  cmd->callback([&ctx, dir, model_path, opt, dry, json] {
    ctx.run = [&ctx, dir, model_path, opt, dry, json] {
      if (!(opt->threshold > 0)) throw InputError("--threshold: expected a number > 0 steps");
      // A dry run changes nothing, so it reads (and takes no writer lock).
      MapStore store =
          MapStore::open(*dir, *dry ? MapStore::Access::kRead : MapStore::Access::kWrite);
      if (!*dry) store.requireWritable();
      auto model = loadMapModel(*model_path);
      const auto t0 = std::chrono::steady_clock::now();
      Progress bar("prune");
      const app::PruneOutcome pruned =
          app::pruneMap(store, *model, *opt, *dry,
                        [&](std::size_t done, std::size_t total) { bar(done, total); });
      bar.done();
      const PruneReport& r = pruned.report;
      const std::size_t before = pruned.nodes_before;
      const bool save = pruned.saved;
      if (*json) {
        JsonWriter j;
        j.beginObject().field("map", *dir).field("model", model->name());
        j.field("threshold", opt->threshold);
        j.field("nodes_before", static_cast<long long>(before));
        j.field("nodes_after", static_cast<long long>(pruned.nodes_after));
        j.key("removed").beginArray();
        for (NodeId id : r.removed) j.value(static_cast<long long>(id));
        j.endArray().key("kept_named").beginArray();
        for (NodeId id : r.kept_named) j.value(static_cast<long long>(id));
        j.endArray().field("edges_added", static_cast<long long>(r.added.size()));
        j.field("model_calls", static_cast<long long>(r.model_calls));
        j.field("seconds", secondsSince(t0)).field("saved", save).endObject();
        ctx.out << j.str() << "\n";
        return 0;
      }
      ctx.out << (*dry ? "would prune " : "pruned ") << r.removed.size() << " of " << before
              << " nodes, " << r.added.size() << " reconnecting edges (" << r.model_calls
              << " model calls, " << std::fixed << std::setprecision(1) << secondsSince(t0)
              << " s)";
      if (!r.kept_named.empty())
        ctx.out << "; kept " << r.kept_named.size() << " redundant named nodes";
      ctx.out << (save ? "; saved" : "") << "\n";
      if (!r.removed.empty()) {
        ctx.out << "  removed";
        for (std::size_t i = 0; i < r.removed.size() && i < 40; ++i) ctx.out << " " << r.removed[i];
        if (r.removed.size() > 40) ctx.out << " ... (" << r.removed.size() - 40 << " more)";
        ctx.out << "\n";
      }
      return 0;
    };
  });
}

// gnm map link
void addLinkCommand(CLI::App* map, CommandContext& ctx) {
  auto* cmd = map->add_subcommand("link",
                                  "Add directed edges where the model predicts a short distance, "
                                  "within and across traversals");
  auto dir = std::make_shared<std::string>();
  auto model_path = std::make_shared<std::string>();
  auto opt = std::make_shared<LinkerOptions>();
  auto dry = std::make_shared<bool>(false);
  auto json = std::make_shared<bool>(false);
  auto model_only = std::make_shared<bool>(false);
  addMapArg(cmd, *dir);
  addModelOption(cmd, *model_path)->required();
  cmd->add_flag("--model-only", *model_only,
                "Link only under the threshold; by default a pair of traversals over it is "
                "linked where their images share one view (feature geometry)");
  cmd->add_option("--threshold", opt->threshold,
                  "Link a -> b when the predicted steps are below this")
      ->capture_default_str();
  cmd->add_option("--top-k", opt->top_k, "Candidates per node by observation similarity (0: none)")
      ->capture_default_str();
  cmd->add_option("--radius", opt->odometry_radius,
                  "Candidates within a traversal closer than this (m)")
      ->capture_default_str();
  cmd->add_option("--batch", opt->batch, "Goal images per model call")->capture_default_str();
  cmd->add_flag("--dry-run", *dry, "Report what would be linked; change nothing");
  addJsonFlag(cmd, *json);
  cmd->callback([&ctx, dir, model_path, opt, dry, json, model_only] {
    ctx.run = [&ctx, dir, model_path, opt, dry, json, model_only] {
      if (!(opt->threshold > 0)) throw InputError("--threshold: expected a number > 0 steps");
      if (opt->batch == 0) throw InputError("--batch: expected a number >= 1");
      // A dry run changes nothing, so it reads (and takes no writer lock).
      MapStore store =
          MapStore::open(*dir, *dry ? MapStore::Access::kRead : MapStore::Access::kWrite);
      if (!*dry) store.requireWritable();
      auto model = loadMapModel(*model_path);
      const auto t0 = std::chrono::steady_clock::now();
      Progress bar("link");
      app::LinkRequest request;
      request.options = *opt;
      request.model_only = *model_only;
      request.dry_run = *dry;
      const app::LinkOutcome linked =
          app::linkMap(store, *model, request,
                       [&](const std::string& stage, std::size_t done, std::size_t total) {
                         bar(done, total, stage);
                       });
      bar.done();
      const LinkReport& r = linked.report;
      const LinkPoseReport& posed = linked.posed;
      const double took = secondsSince(t0);
      const std::size_t across = linked.across_traversals;
      const bool save = linked.saved;
      if (*json) {
        JsonWriter j;
        j.beginObject().field("map", *dir).field("model", model->name());
        j.field("threshold", opt->threshold);
        j.field("candidate_pairs", static_cast<long long>(r.candidate_pairs));
        j.field("scored", static_cast<long long>(r.scored));
        j.field("model_calls", static_cast<long long>(r.model_calls));
        j.field("embeddings_computed", static_cast<long long>(r.embeddings_computed));
        j.field("added", static_cast<long long>(r.added.size()));
        j.field("across_traversals", static_cast<long long>(across));
        j.field("by_view", static_cast<long long>(r.by_place));
        j.field("poses_asked", static_cast<long long>(posed.asked));
        j.field("posed", static_cast<long long>(posed.posed));
        j.key("edges").beginArray();
        for (const auto& e : r.added) {
          j.beginObject().field("from", static_cast<long long>(e.from));
          j.field("to", static_cast<long long>(e.to)).field("distance", e.distance).endObject();
        }
        j.endArray().field("seconds", took).field("saved", save).endObject();
        ctx.out << j.str() << "\n";
        return 0;
      }
      ctx.out << (*dry ? "would link " : "linked ") << r.added.size() << " edges (" << across
              << " across traversals, " << r.by_place
              << " over the threshold where the images share a view) from " << r.candidate_pairs
              << " candidate pairs: " << r.scored << " directions scored in " << r.model_calls
              << " model calls; " << posed.posed << " of " << posed.asked
              << " node pairs between traversals given a relative pose from their images, "
              << std::fixed << std::setprecision(1) << took << " s" << (save ? "; saved" : "")
              << "\n";
      return 0;
    };
  });
}

}  // namespace

void registerMapCommands(CLI::App& app, CommandContext& ctx) {
  auto* map =
      addCommandGroup(app, "map", "Record, inspect, edit, prune, link and check topological maps");
  for (auto add :
       {addInfoCommand, addCheckCommand, addShowCommand, addImportCommand, addExportCommand,
        addPruneCommand, addLinkCommand, addRecordCommand, addEditCommand})
    add(map, ctx);
}

}  // namespace gnm::cli
