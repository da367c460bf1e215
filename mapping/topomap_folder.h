#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "mapping/map_store.h"
#include "mapping/node_images.h"
#include "mapping/topo_map.h"

namespace gnm {

// The authors' topological map format: a folder of 0.png, 1.png, ... saved every dt seconds
// along one teleoperated traversal; nothing else (no poses, no edges, no times).
struct TopomapImportOptions {
  // Seconds between the saved frames (the authors save one a second).
  static constexpr double kDefaultDt = 1.0;
  // The frame rate the model's steps count in (the authors' robots and training data: 4 Hz).
  static constexpr double kDefaultRate = 4.0;
  double dt = kDefaultDt;
  double rate = kDefaultRate;
  std::string robot = "unknown";
};

// The numbered images of an authors' topomap folder, in order; InputError for an empty folder,
// a .png not named by an integer, or a gap in the numbering.
std::vector<std::filesystem::path> topomapImages(const std::filesystem::path& dir);

// A new map at `out` holding the folder as one traversal: node i at time i * dt, no odometry,
// temporal edges i -> i+1 of dt * rate steps. On failure nothing is left at `out`.
std::size_t importTopomap(const std::filesystem::path& topomap_dir,
                          const std::filesystem::path& out, const TopomapImportOptions& options);

// Writes `nodes` (in order) as out/0.png, out/1.png, ...; `out` must not exist or be empty.
void exportTopomap(const TopoMap& map, NodeImages& images, const std::vector<NodeId>& nodes,
                   const std::filesystem::path& out);

}  // namespace gnm
