#pragma once

#include <functional>
#include <iosfwd>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "mapping/distance_model.h"
#include "mapping/map_store.h"
#include "mapping/node_images.h"
#include "mapping/topo_map.h"

namespace gnm {

// The commands of `gnm map edit`, on a map loaded in memory: list, show, name, tag, untag,
// delete node|edge, add edge, prune, link, plan, undo, save, lock, unlock, info, help, quit.
// Edits change the in-memory map (each one undoable) until `save` writes it in one transaction.
// The line editor (history, completion) is the caller's; this class parses and runs lines.
// A bad command, an unknown node or an edit of a read-only map throws InputError and changes
// nothing.
class MapEditor {
 public:
  struct Hooks {
    // Draws an image for a person (truecolor half-blocks in a terminal); unset: skipped.
    std::function<void(const cv::Mat&, std::ostream&)> show_image;
    // The model for prune and link, loaded on first use; unset: those commands explain how to
    // give one.
    std::function<DistanceModel&()> model;
  };
  static constexpr std::size_t kUndoDepth = 100;

  MapEditor(MapStore& store, std::ostream& out, Hooks hooks);
  ~MapEditor();

  // Runs one command line (blank lines and # comments do nothing). Returns false once the
  // session should end (quit).
  bool execute(const std::string& line);
  // Runs "cmd; cmd; ..." (newlines separate too), stopping at the first error (it propagates).
  bool executeScript(const std::string& script);

  bool dirty() const { return dirty_; }
  const TopoMap& map() const { return map_; }

  // Completions for the word being typed at the end of `line`.
  std::vector<std::string> complete(const std::string& line) const;
  static const std::vector<std::string>& commandNames();
  static std::vector<std::string> tokenize(const std::string& line);
  static std::vector<std::string> splitScript(const std::string& script);

 private:
  void requireWritable() const;
  void snapshot(const std::string& what);
  DistanceModel& model();
  void cmdHelp();
  void cmdInfo();
  void cmdList(const std::vector<std::string>& args);
  void cmdShow(const std::vector<std::string>& args);
  void cmdPlan(const std::vector<std::string>& args);
  void cmdPrune(const std::vector<std::string>& args);
  void cmdLink(const std::vector<std::string>& args);
  void printNode(const MapNode& n);

  MapStore& store_;
  std::ostream& out_;
  Hooks hooks_;
  TopoMap map_;
  NodeImages images_;
  struct Undo {
    TopoMap map;
    std::string what;
  };
  std::vector<Undo> undo_;
  bool dirty_ = false;
};

}  // namespace gnm
