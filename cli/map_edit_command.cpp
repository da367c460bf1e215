// gnm map edit: an interactive shell on a map (history, Tab completion, undo), or a script.
#include <editline/readline.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>

#include "cli/map_commands.h"
#include "core/errors.h"
#include "core/terminal_image.h"
#include "mapping/map_editor.h"
#include "mapping/map_store.h"

namespace gnm::cli {
namespace {

// Draws a node image in the terminal as truecolor half blocks, sized to the terminal.
void showInTerminal(const cv::Mat& image, std::ostream& out) {
  if (!isatty(STDOUT_FILENO)) {
    out << "  (image not drawn: stdout is not a terminal; `show NODE --png FILE` writes it)\n";
    return;
  }
  const TerminalSize size = terminalSize(STDOUT_FILENO).value_or(TerminalSize{});
  out << halfBlockImage(image, std::min(size.cols, 100), std::max(4, size.rows - 6));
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

}  // namespace

// gnm map edit
void addEditCommand(CLI::App* map, CommandContext& ctx) {
  auto* cmd =
      map->add_subcommand("edit", "An interactive shell on a map (history, Tab completion, undo)");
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
          if (!model) model = loadMapModel(*model_path);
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

}  // namespace gnm::cli
