// gnm map ...: info, check, show, import, export, edit (and, with a model, prune and link; with
// a robot, record).
#include <editline/readline.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "cli/command_context.h"
#include "core/errors.h"
#include "core/json_writer.h"
#include "mapping/map_checker.h"
#include "mapping/map_editor.h"
#include "mapping/map_renderer.h"
#include "mapping/map_store.h"
#include "mapping/planner.h"
#include "mapping/topomap_folder.h"

namespace gnm::cli {
namespace {
namespace fs = std::filesystem;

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

// ---- gnm map edit: the interactive shell

MapEditor* g_completion_editor = nullptr;
std::vector<std::string> g_completions;

char* completionGenerator(const char* /*text*/, int state) {
  if (state < 0 || static_cast<std::size_t>(state) >= g_completions.size()) return nullptr;
  return strdup(g_completions[state].c_str());
}

char** completeLine(const char* text, int start, int end) {
  g_completions.clear();
  if (g_completion_editor) {
    const std::string line(rl_line_buffer, rl_line_buffer + end);
    g_completions = g_completion_editor->complete(line);
  }
  (void)start;
  (void)text;
  rl_attempted_completion_over = 1;
  return rl_completion_matches(text, completionGenerator);
}

std::string historyFile() {
  const char* home = std::getenv("HOME");
  return home ? std::string(home) + "/.gnm_map_history" : std::string();
}

int runInteractive(MapEditor& editor, const std::string& map_name) {
  g_completion_editor = &editor;
  rl_readline_name = "gnm";
  rl_attempted_completion_function = completeLine;
  using_history();
  stifle_history(1000);
  const std::string hist = historyFile();
  if (!hist.empty()) read_history(hist.c_str());
  std::cout << "gnm map edit " << map_name << ": `help` lists the commands, Tab completes\n";
  bool warned_eof = false;
  bool running = true;
  while (running) {
    const std::string prompt = std::string("map") + (editor.dirty() ? "*" : "") + "> ";
    char* raw = readline(prompt.c_str());
    if (!raw) {
      if (editor.dirty() && !warned_eof) {
        std::cout << "\nunsaved changes: `save`, or end again to discard them\n";
        warned_eof = true;
        continue;
      }
      std::cout << "\n";
      break;
    }
    warned_eof = false;
    const std::string line(raw);
    std::free(raw);
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    add_history(line.c_str());
    try {
      running = editor.execute(line);
    } catch (const InputError& e) {
      std::cout << "error: " << e.what() << "\n";
    } catch (const std::exception& e) {
      std::cout << "failed: " << e.what() << "\n";
    }
  }
  if (!hist.empty()) write_history(hist.c_str());
  g_completion_editor = nullptr;
  return 0;
}

// A map directory argument: the path as given, checked to exist.
CLI::Option* addMapArg(CLI::App* cmd, std::string& target) {
  return cmd->add_option("map", target, "The map directory")->required();
}

}  // namespace

void registerMapCommands(CLI::App& app, CommandContext& ctx) {
  auto* map =
      app.add_subcommand("map", "Record, inspect, edit, prune, link and check topological maps");
  map->require_subcommand(1);

  // gnm map info
  {
    auto* cmd = map->add_subcommand("info", "Metadata, counts and traversals of a map");
    auto dir = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    addMapArg(cmd, *dir);
    cmd->add_flag("--json", *json, "Print JSON");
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
  {
    auto* cmd = map->add_subcommand(
        "check", "Check a map's database and images; exit 0 clean, 1 problems found, 2 unreadable");
    auto dir = std::make_shared<std::string>();
    auto repair = std::make_shared<bool>(false);
    auto json = std::make_shared<bool>(false);
    addMapArg(cmd, *dir);
    cmd->add_flag("--repair", *repair,
                  "Remove dangling rows (nodes whose image is missing, edges and tags naming "
                  "missing nodes) and partial .tmp images; nothing else");
    cmd->add_flag("--json", *json, "Print JSON");
    cmd->callback([&ctx, dir, repair, json] {
      ctx.run = [&ctx, dir, repair, json] {
        const MapCheckReport r = checkMap(*dir, *repair);
        if (!r.readable) throw InputError(r.problem);
        if (*json) {
          JsonWriter j;
          j.beginObject()
              .field("map", *dir)
              .field("clean", r.clean())
              .field("integrity", r.integrity);
          j.field("format_version", r.format_version)
              .field("nodes", static_cast<long long>(r.nodes));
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
          j.field("files_removed", static_cast<long long>(r.files_removed)).endObject();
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
          if (!r.clean() && !r.repaired)
            ctx.out << "  `gnm map check " << *dir << " --repair` removes the dangling rows\n";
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
  {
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
        bool ok = false;
        try {
          ok = cv::imwrite(*out, picture);
        } catch (const cv::Exception&) {
        }
        if (!ok) throw InputError(*out + ": cannot write a PNG there");
        ctx.out << "wrote " << *out << " (" << picture.cols << "x" << picture.rows << ", "
                << m.nodeCount() << " nodes, " << m.edgeCount() << " edges)\n";
        return 0;
      };
    });
  }

  // gnm map import
  {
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
        ctx.out << "imported " << n << " nodes into " << *out
                << " (one traversal, temporal edges of " << opt->dt * opt->rate
                << " steps, no odometry)\n";
        return 0;
      };
    });
  }

  // gnm map export
  {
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
            ctx.out << "no path from " << a << " to " << b << " in " << *dir << "\n";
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

  // gnm map edit
  {
    auto* cmd = map->add_subcommand(
        "edit", "An interactive shell on a map (history, Tab completion, undo)");
    auto dir = std::make_shared<std::string>();
    auto script = std::make_shared<std::string>();
    addMapArg(cmd, *dir);
    cmd->add_option("-c,--commands", *script,
                    "Run these commands (separated by ; or newlines) and exit");
    cmd->callback([&ctx, dir, script] {
      ctx.run = [&ctx, dir, script] {
        MapStore store = MapStore::open(*dir, MapStore::Access::kWrite);
        MapEditor::Hooks hooks;
        MapEditor editor(store, ctx.out, hooks);
        const bool interactive = script->empty() && isatty(STDIN_FILENO);
        if (interactive) return runInteractive(editor, *dir);
        if (!script->empty()) {
          editor.executeScript(*script);
        } else {
          std::string line;
          while (std::getline(std::cin, line))
            if (!editor.execute(line)) break;
        }
        if (editor.dirty())
          std::cerr << "gnm: warning: unsaved changes discarded (end the commands with `save`)\n";
        return 0;
      };
    });
  }
}

}  // namespace gnm::cli
