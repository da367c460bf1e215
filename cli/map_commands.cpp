// gnm map ...: record, info, check, show, import, export, edit, prune, link.
#include <editline/readline.h>
#include <spdlog/spdlog.h>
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
#include "app/interrupt_scope.h"
#include "app/map_building.h"
#include "app/robot_from_flags.h"
#include "app/teleop_drive.h"
#include "cli/command_context.h"
#include "core/errors.h"
#include "core/json_writer.h"
#include "core/terminal_image.h"
#include "mapping/linker.h"
#include "mapping/map_checker.h"
#include "mapping/map_editor.h"
#include "mapping/map_renderer.h"
#include "mapping/map_store.h"
#include "mapping/node_embeddings.h"
#include "mapping/path_explanation.h"
#include "mapping/planner.h"
#include "mapping/pruner.h"
#include "mapping/recorder.h"
#include "mapping/topomap_folder.h"
#include "policy/gnm_model.h"
#include "policy/link_pose.h"
#include "policy/view_place_check.h"
#include "robots/robot_catalog.h"
#include "robots/robot_factory.h"
#include "robots/sim/ground_truth.h"
#include "robots/sim/sim_options.h"
#include "robots/sim/world.h"
#include "robots/teleop/make_teleop.h"
#include "robots/teleop/teleop_path.h"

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

std::unique_ptr<GnmModel> loadModel(const std::string& path) {
  if (path.empty()) throw InputError("--model: give a model bundle (NAME.yaml)");
  return GnmModel::load(path);
}

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Draws a node image in the terminal as truecolor half blocks, sized to the terminal.
void showInTerminal(const cv::Mat& image, std::ostream& out) {
  if (!isatty(STDOUT_FILENO)) {
    out << "  (image not drawn: stdout is not a terminal; `show NODE --png FILE` writes it)\n";
    return;
  }
  const TerminalSize size = terminalSize(STDOUT_FILENO).value_or(TerminalSize{});
  out << halfBlockImage(image, std::min(size.cols, 100), std::max(4, size.rows - 6));
}

// ---- gnm map record

struct RecordArgs {
  std::string robot, world, start, teleop = "keyboard", out, model;
  std::optional<double> dt, max_gap;
  double duration = 0;
  bool append = false, realtime = false;
  std::uint64_t seed = 1;
};

// The robot loop of a recording: frames from a Robot, commands from a TeleopSource, nodes from
// the Recorder. Lives here because mapping/ may not know robots/.
int recordMap(CommandContext& ctx, const RecordArgs& o) {
  const RobotConfig robot = RobotCatalog().load(o.robot);
  RecorderOptions ropt;
  ropt.max_gap = o.max_gap;
  ropt.dt = o.dt;
  if (!ropt.dt && !ropt.max_gap) ropt.dt = 1.0;
  std::unique_ptr<GnmModel> gnm;
  if (!o.model.empty()) gnm = loadModel(o.model);
  const bool human = o.teleop == "keyboard" || o.teleop.rfind("joystick", 0) == 0;
  const app::RobotFlags flags{o.world, o.start, o.seed,
                              human || o.realtime ? std::optional<bool>(true) : std::nullopt};
  std::optional<Pose2> path_start;
  if (!o.world.empty() && o.start.empty() && o.teleop.rfind("path:", 0) == 0)
    path_start = TeleopPath::load(o.teleop.substr(5)).start;
  app::OpenedRobot opened = app::openRobot(robot, flags, path_start);
  Robot& r = *opened.robot;
  // Where the simulator placed the robot, kept with the traversal for simulated missions.
  if (const GroundTruth* gt = groundTruthOf(r)) ropt.world_start = gt->truePose();
  std::optional<MapStore> store;
  if (o.append) {
    if (!MapStore::exists(o.out))
      throw InputError(o.out + ": no map to append to (drop --append to make a new one)");
    store.emplace(MapStore::open(o.out, MapStore::Access::kWrite));
    store->requireWritable();
  } else {
    store.emplace(MapStore::create(o.out, robot.name, gnm ? gnm->name() : ""));
  }
  Recorder recorder(*store, robot.name, robot.frame_rate, ropt, gnm.get());

  const app::InterruptScope interrupt;
  r.start();
  auto teleop = makeTeleop(o.teleop, r);
  const bool tty = isatty(STDERR_FILENO);
  const auto wall0 = std::chrono::steady_clock::now();
  std::size_t last_reported = 0;
  app::TeleopDriveHooks hooks;
  hooks.before_frame = [&]() -> std::optional<std::string> {
    if (interrupt.requested()) return "interrupted (Ctrl-C)";
    return std::nullopt;
  };
  hooks.on_events = [](const std::vector<RobotEvent>& events) {
    for (const auto& e : events)
      if (e.kind != RobotEvent::Kind::kInfo) spdlog::warn("t {:.2f} s: {}", e.stamp, e.message);
  };
  hooks.on_frame = [&](const Frame&) -> std::optional<std::string> {
    if (o.duration > 0 && recorder.status().elapsed >= o.duration)
      return "the duration was reached";
    return std::nullopt;
  };
  hooks.after_command = [&](const Frame& frame) {
    recorder.addFrame(frame);
    const RecordStatus& st = recorder.status();
    if (tty) {
      std::fprintf(stderr,
                   "\r\x1b[Krecording %s: traversal %d, %zu nodes, %zu frames, %.1f s, gap %.2f %s",
                   o.out.c_str(), st.traversal, st.nodes, st.frames, st.elapsed, st.gap,
                   gnm && ropt.max_gap ? "steps" : "s");
    } else if (st.nodes != last_reported && st.nodes % 25 == 0) {
      std::fprintf(stderr, "recording %s: traversal %d, %zu nodes, %.1f s\n", o.out.c_str(),
                   st.traversal, st.nodes, st.elapsed);
    }
    last_reported = st.nodes;
  };
  std::string why;
  try {
    why = app::driveByTeleop(r, *teleop, hooks);
  } catch (...) {
    // The robot first; then save the last frame if we can, but the error the user sees is the
    // first one (a full disk, a dead robot), never one thrown while finishing.
    r.stop();
    try {
      recorder.finish();
    } catch (const std::exception& e) {
      spdlog::warn("the last frame was not saved: {}", e.what());
    }
    throw;
  }
  // Ctrl-C stops the robot first, then saves, then exits.
  r.stop();
  teleop.reset();  // restores the terminal before printing
  recorder.finish();
  if (tty) std::fprintf(stderr, "\r\x1b[K");
  const RecordStatus& st = recorder.status();
  ctx.out << "recorded traversal " << st.traversal << " of " << o.out << ": " << st.nodes
          << " nodes from " << st.frames << " frames over " << std::fixed << std::setprecision(1)
          << st.elapsed << " s of robot time (" << seconds(wall0) << " s wall); " << why << "\n";
  return 0;
}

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
                  "Rebuild a damaged database from the rows it can read, drop nodes whose image "
                  "is missing or does not decode (reconnecting their neighbours), dangling rows "
                  "and partial .tmp images, clear an unfinished map; what it cannot fix goes to "
                  "MAP/quarantine/ with a report");
    cmd->add_flag("--json", *json, "Print JSON");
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
                    << (r.integrity != "ok" ? "rebuilds the database from what it can read and "
                                            : "")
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
        app::writeImageFile(*out, picture);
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
  {
    auto* cmd = map->add_subcommand(
        "prune", "Drop nodes the model says are redundant, reconnecting their neighbours");
    auto dir = std::make_shared<std::string>();
    auto model_path = std::make_shared<std::string>();
    auto opt = std::make_shared<PrunerOptions>();
    auto dry = std::make_shared<bool>(false);
    auto json = std::make_shared<bool>(false);
    addMapArg(cmd, *dir);
    cmd->add_option("--model", *model_path, "Model bundle (NAME.yaml)")->required();
    cmd->add_option("--threshold", opt->threshold,
                    "A node goes when every predecessor reaches every successor within this many "
                    "steps")
        ->capture_default_str();
    cmd->add_flag("--dry-run", *dry, "Report what would go; change nothing");
    cmd->add_flag("--json", *json, "Print JSON");
    cmd->callback([&ctx, dir, model_path, opt, dry, json] {
      ctx.run = [&ctx, dir, model_path, opt, dry, json] {
        if (!(opt->threshold > 0)) throw InputError("--threshold: expected a number > 0 steps");
        // A dry run changes nothing, so it reads (and takes no writer lock).
        MapStore store =
            MapStore::open(*dir, *dry ? MapStore::Access::kRead : MapStore::Access::kWrite);
        if (!*dry) store.requireWritable();
        auto model = loadModel(*model_path);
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
          j.field("seconds", seconds(t0)).field("saved", save).endObject();
          ctx.out << j.str() << "\n";
          return 0;
        }
        ctx.out << (*dry ? "would prune " : "pruned ") << r.removed.size() << " of " << before
                << " nodes, " << r.added.size() << " reconnecting edges (" << r.model_calls
                << " model calls, " << std::fixed << std::setprecision(1) << seconds(t0) << " s)";
        if (!r.kept_named.empty())
          ctx.out << "; kept " << r.kept_named.size() << " redundant named nodes";
        ctx.out << (save ? "; saved" : "") << "\n";
        if (!r.removed.empty()) {
          ctx.out << "  removed";
          for (std::size_t i = 0; i < r.removed.size() && i < 40; ++i)
            ctx.out << " " << r.removed[i];
          if (r.removed.size() > 40) ctx.out << " ... (" << r.removed.size() - 40 << " more)";
          ctx.out << "\n";
        }
        return 0;
      };
    });
  }

  // gnm map link
  {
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
    cmd->add_option("--model", *model_path, "Model bundle (NAME.yaml)")->required();
    cmd->add_flag("--model-only", *model_only,
                  "Link only under the threshold; by default a pair of traversals over it is "
                  "linked where their images share one view (feature geometry)");
    cmd->add_option("--threshold", opt->threshold,
                    "Link a -> b when the predicted steps are below this")
        ->capture_default_str();
    cmd->add_option("--top-k", opt->top_k,
                    "Candidates per node by observation similarity (0: none)")
        ->capture_default_str();
    cmd->add_option("--radius", opt->odometry_radius,
                    "Candidates within a traversal closer than this (m)")
        ->capture_default_str();
    cmd->add_option("--batch", opt->batch, "Goal images per model call")->capture_default_str();
    cmd->add_flag("--dry-run", *dry, "Report what would be linked; change nothing");
    cmd->add_flag("--json", *json, "Print JSON");
    cmd->callback([&ctx, dir, model_path, opt, dry, json, model_only] {
      ctx.run = [&ctx, dir, model_path, opt, dry, json, model_only] {
        if (!(opt->threshold > 0)) throw InputError("--threshold: expected a number > 0 steps");
        if (opt->batch == 0) throw InputError("--batch: expected a number >= 1");
        // A dry run changes nothing, so it reads (and takes no writer lock).
        MapStore store =
            MapStore::open(*dir, *dry ? MapStore::Access::kRead : MapStore::Access::kWrite);
        if (!*dry) store.requireWritable();
        auto model = loadModel(*model_path);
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
        const double took = seconds(t0);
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

  // gnm map record
  {
    auto o = std::make_shared<RecordArgs>();
    auto* cmd = map->add_subcommand(
        "record", "Record a teleoperated traversal into a map (Ctrl-C stops the robot and saves)");
    cmd->add_option("--robot", o->robot, "Robot name or YAML file")->required();
    cmd->add_option("--sim", o->world,
                    "Drive the simulator in this world (.ot or .bt) instead of the robot's driver");
    cmd->add_option("--start", o->start,
                    "Simulator start pose x,y,yaw (default: the path's start, else a free pose)");
    cmd->add_option("--teleop", o->teleop, "keyboard | joystick[:DEVICE] | path:FILE")
        ->capture_default_str();
    cmd->add_option("--out", o->out, "The map directory (new, or existing with --append)")
        ->required();
    cmd->add_option("--dt", o->dt,
                    "A node every this many seconds of robot time (default 1 without --max-gap)");
    auto* model = cmd->add_option(
        "--model", o->model, "Model bundle (NAME.yaml): temporal edges get its predicted distance");
    cmd->add_option("--max-gap", o->max_gap,
                    "With --model: a node when the predicted distance from the last node exceeds "
                    "this many steps")
        ->needs(model);
    cmd->add_flag("--append", o->append, "Add a new traversal to an existing map");
    cmd->add_option("--duration", o->duration, "Stop after this many seconds of robot time");
    cmd->add_flag("--realtime", o->realtime,
                  "Pace the simulator to the wall clock (always on for keyboard and joystick)");
    cmd->add_option("--seed", o->seed,
                    "Simulator seed (odometry drift, dropped frames, image noise)");
    cmd->callback([&ctx, o] { ctx.run = [&ctx, o] { return recordMap(ctx, *o); }; });
  }

  // gnm map edit
  {
    auto* cmd = map->add_subcommand(
        "edit", "An interactive shell on a map (history, Tab completion, undo)");
    auto dir = std::make_shared<std::string>();
    auto script = std::make_shared<std::string>();
    addMapArg(cmd, *dir);
    auto model_path = std::make_shared<std::string>();
    cmd->add_option("-c,--commands", *script,
                    "Run these commands (separated by ; or newlines) and exit");
    cmd->add_option("--model", *model_path, "Model bundle (NAME.yaml) for prune and link");
    cmd->callback([&ctx, dir, script, model_path] {
      ctx.run = [&ctx, dir, script, model_path] {
        MapStore store = MapStore::open(*dir, MapStore::Access::kWrite);
        std::unique_ptr<GnmModel> model;
        MapEditor::Hooks hooks;
        hooks.show_image = showInTerminal;
        if (!model_path->empty()) {
          hooks.model = [&model, model_path]() -> DistanceModel& {
            if (!model) model = loadModel(*model_path);
            return *model;
          };
        }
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
