#include "mapping/topomap_folder.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"

namespace gnm {
namespace fs = std::filesystem;

std::vector<fs::path> topomapImages(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": no such topomap folder");
  std::map<long long, fs::path> numbered;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".png") continue;
    const std::string stem = entry.path().stem().string();
    if (stem.empty() ||
        !std::all_of(stem.begin(), stem.end(), [](unsigned char c) { return std::isdigit(c); }))
      throw InputError(
          entry.path().string() +
          ": a topomap folder holds 0.png, 1.png, ... only; this name is not a number");
    numbered[std::stoll(stem)] = entry.path();
  }
  if (numbered.empty()) throw InputError(dir.string() + ": no 0.png, 1.png, ... in this folder");
  std::vector<fs::path> out;
  long long expect = 0;
  for (const auto& [index, path] : numbered) {
    if (index != expect)
      throw InputError(dir.string() + ": " + std::to_string(expect) +
                       ".png is missing (the images must be numbered 0, 1, 2, ... without gaps)");
    out.push_back(path);
    ++expect;
  }
  return out;
}

std::size_t importTopomap(const fs::path& topomap_dir, const fs::path& out,
                          const TopomapImportOptions& options) {
  if (!(options.dt > 0)) throw InputError("--dt: expected a number > 0 seconds");
  if (!(options.rate > 0)) throw InputError("--rate: expected a number > 0 Hz");
  const std::vector<fs::path> files = topomapImages(topomap_dir);
  const bool existed = fs::exists(out);
  try {
    MapStore store = MapStore::create(out, options.robot);
    const int traversal = store.beginTraversal(options.robot, "import");
    TopoMap map = store.load();
    NodeId prev = -1;
    for (std::size_t i = 0; i < files.size(); ++i) {
      const cv::Mat image = cv::imread(files[i].string(), cv::IMREAD_COLOR);
      if (image.empty()) throw InputError(files[i].string() + ": not a readable PNG image");
      MapNode n;
      n.id = static_cast<NodeId>(i);
      n.image = store.writeImage(n.id, image);
      n.time = static_cast<double>(i) * options.dt;
      n.traversal = traversal;
      map.addNode(n);
      if (prev >= 0) map.addEdge({prev, n.id, options.dt * options.rate, EdgeKind::kTemporal, ""});
      prev = n.id;
    }
    store.save(map);
  } catch (...) {
    std::error_code ec;
    if (!existed)
      fs::remove_all(out, ec);
    else if (fs::exists(out / MapStore::kDatabaseFile) &&
             fs::is_directory(out / MapStore::kImagesDir)) {
      // An empty folder we were given: leave it empty again.
      fs::remove(out / MapStore::kDatabaseFile, ec);
      for (const char* suffix : {"-wal", "-shm"})
        fs::remove(out / (std::string(MapStore::kDatabaseFile) + suffix), ec);
      fs::remove_all(out / MapStore::kImagesDir, ec);
    }
    throw;
  }
  return files.size();
}

void exportTopomap(const TopoMap& map, NodeImages& images, const std::vector<NodeId>& nodes,
                   const fs::path& out) {
  if (nodes.empty()) throw InputError("nothing to export: no nodes chosen");
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    throw InputError(out.string() +
                     ": exists and is not an empty folder; give a new topomap folder");
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError(out.string() + ": cannot create the folder (" + ec.message() + ")");
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const MapNode& n = map.node(nodes[i]);
    const fs::path dst = out / (std::to_string(i) + ".png");
    const fs::path src = images.mapDir() / n.image;
    if (!images.mapDir().empty() && fs::exists(src)) {
      fs::copy_file(src, dst, fs::copy_options::overwrite_existing);  // byte-exact
    } else if (!cv::imwrite(dst.string(), images.get(n))) {
      throw InputError(dst.string() + ": cannot write the image");
    }
  }
}

}  // namespace gnm
