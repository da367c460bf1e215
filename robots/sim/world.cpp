#include "robots/sim/world.h"

#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.h"

namespace gnm::sim {
namespace {

constexpr int kKeyOffset = 32768;  // OctoMap's tree_max_val: key = index + 32768
constexpr std::size_t kMaxBricks = std::size_t{1} << 27;    // 128 M bricks (512 MB of table)
constexpr std::uint32_t kUnsetGround = rgb(120, 112, 100);  // ground under a .bt world

const char* kTextHeader = "# Octomap OcTree file";
const char* kBinaryHeader = "# Octomap OcTree binary file";

// A ColorOcTree that prunes eight children only when they agree in occupancy *and* colour.
// (ColorOcTree's own pruning ignores colour and averages it, which would blur a world's
// textures on save.) The file it writes is an ordinary ColorOcTree.
class ExactColorOcTree : public octomap::ColorOcTree {
 public:
  using ColorOcTree::ColorOcTree;
  bool isNodeCollapsible(const octomap::ColorOcTreeNode* node) const override {
    return octomap::OcTreeBaseImpl<octomap::ColorOcTreeNode,
                                   octomap::AbstractOccupancyOcTree>::isNodeCollapsible(node);
  }
};

struct TreeHeader {
  bool binary = false;
  std::string id;
  std::size_t size = 0;
  double res = 0;
};

[[noreturn]] void corrupt(const std::string& path, const std::string& why) {
  throw InputError("world file '" + path + "': " + why);
}

// Reads the text header OctoMap writes before the tree data (both .ot and .bt have one):
// the magic first line, then "id", "size", "res" and "data" keywords; '#' lines are comments.
TreeHeader readHeader(std::istream& in, const std::string& path) {
  TreeHeader h;
  std::string line;
  if (!std::getline(in, line)) corrupt(path, "empty file (expected an OctoMap .ot or .bt file)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.rfind(kBinaryHeader, 0) == 0) {
    h.binary = true;
  } else if (line.rfind(kTextHeader, 0) != 0) {
    corrupt(path, "not an OctoMap file (expected the first line '" + std::string(kTextHeader) +
                      "' of a .ot or '" + kBinaryHeader + "' of a .bt)");
  }
  bool have_res = false, have_size = false;
  std::string token;
  while (in >> token) {
    if (token == "data") {
      in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
      if (h.id.empty()) corrupt(path, "header has no 'id' line");
      if (!have_res || !(h.res > 0)) corrupt(path, "header has no valid 'res' line");
      if (!have_size) corrupt(path, "header has no 'size' line");
      return h;
    }
    if (token[0] == '#') {
      in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    } else if (token == "id") {
      in >> h.id;
    } else if (token == "res") {
      have_res = static_cast<bool>(in >> h.res);
    } else if (token == "size") {
      have_size = static_cast<bool>(in >> h.size);
    } else {
      corrupt(path, "unexpected header token '" + token + "'");
    }
    if (!in) corrupt(path, "broken header");
  }
  corrupt(path, "header ends before 'data'");
}

constexpr int kTreeDepth = 16;

// Walks the node records of a tree's data as OctoMap writes them, without building anything:
// text (.ot) records are a node's data (`node_bytes` - 1 bytes) and a byte of child flags, in
// depth-first order; binary (.bt) records are two bytes of 2-bit child codes for each node that
// has children. Returns the number of nodes; a corrupt InputError if the records run out, nest
// deeper than an octree can, or leave bytes over.
std::size_t checkTreeData(const std::string& data, bool binary, int node_bytes,
                          const std::string& path) {
  std::size_t pos = 0, nodes = 1;
  auto need = [&](std::size_t n) {
    if (pos + n > data.size()) corrupt(path, "the tree data ends early (truncated file)");
  };
  auto visit = [&](auto&& self, int depth) -> void {
    // A text record exists for every node (leaves at depth 16); a binary one only for nodes
    // with children, which a depth-16 node cannot have.
    if (depth > kTreeDepth || (binary && depth == kTreeDepth))
      corrupt(path, "the tree nests deeper than an octree can (corrupt file)");
    if (binary) {
      need(2);
      const unsigned char a = static_cast<unsigned char>(data[pos]),
                          b = static_cast<unsigned char>(data[pos + 1]);
      pos += 2;
      int inner[8], n_inner = 0;
      for (int i = 0; i < 8; ++i) {
        const unsigned char byte = i < 4 ? a : b;
        const int code = (byte >> ((i % 4) * 2)) & 3;  // bit 2i: low, bit 2i+1: high
        if (code != 0) ++nodes;
        if (code == 3) inner[n_inner++] = i;
      }
      for (int n = 0; n < n_inner; ++n) self(self, depth + 1);
    } else {
      need(static_cast<std::size_t>(node_bytes));
      const unsigned char children = static_cast<unsigned char>(data[pos + node_bytes - 1]);
      pos += static_cast<std::size_t>(node_bytes);
      for (int i = 0; i < 8; ++i)
        if (children & (1u << i)) {
          ++nodes;
          self(self, depth + 1);
        }
    }
  };
  visit(visit, 0);
  while (pos < data.size() && std::isspace(static_cast<unsigned char>(data[pos]))) ++pos;
  if (pos != data.size()) corrupt(path, "unexpected bytes after the tree data (corrupt file)");
  return nodes;
}

// Occupied leaves of any OctoMap tree as (lowest-corner index, side in voxels, colour) calls.
template <typename Tree, typename F>
void forEachOccupiedLeaf(const Tree& tree, F&& f) {
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::OcTreeKey k = it.getIndexKey();
    const int side = 1 << (depth - it.getDepth());
    f(Eigen::Vector3i(int(k[0]) - kKeyOffset, int(k[1]) - kKeyOffset, int(k[2]) - kKeyOffset), side,
      &*it);
  }
}

// A colour ramp for worlds without colours (a .bt): blue low, through green and yellow, to red.
std::uint32_t heightColor(double t) {
  static const int stops[5][3] = {
      {50, 70, 170}, {40, 150, 170}, {70, 170, 60}, {220, 200, 60}, {200, 70, 50}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int a = std::min(3, static_cast<int>(t));
  const double f = t - a;
  return rgb(static_cast<int>(stops[a][0] + (stops[a + 1][0] - stops[a][0]) * f),
             static_cast<int>(stops[a][1] + (stops[a + 1][1] - stops[a][1]) * f),
             static_cast<int>(stops[a][2] + (stops[a + 1][2] - stops[a][2]) * f));
}

// Builds a World from the occupied leaves of a tree. color(node, k, top_k) gives a voxel's
// colour at height index k.
struct Loaded {
  World world;
  std::size_t file_voxels;
};

template <typename Tree, typename ColorFn>
Loaded worldFromTree(const Tree& tree, double res, const std::string& path, ColorFn color) {
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(INT_MAX), hi = Eigen::Vector3i::Constant(INT_MIN);
  bool any = false;
  forEachOccupiedLeaf(tree, [&](const Eigen::Vector3i& c, int side, const auto*) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c + Eigen::Vector3i::Constant(side - 1));
    any = true;
  });
  if (!any) corrupt(path, "the tree has no occupied voxels (an empty world)");
  const int top = std::max(hi.z(), 0);
  const Eigen::Vector3i min(lo.x(), lo.y(), 0);
  const Eigen::Vector3i size(hi.x() - lo.x() + 1, hi.y() - lo.y() + 1, top + 1);
  constexpr int B = VoxelGrid::kBrick;
  const std::size_t bricks =
      std::size_t((size.x() + B - 1) / B) * ((size.y() + B - 1) / B) * ((size.z() + B - 1) / B);
  if (bricks > kMaxBricks) {
    std::ostringstream os;
    os << "the world is too large for the simulator (" << size.x() * res << " x " << size.y() * res
       << " x " << size.z() * res << " m at " << res << " m voxels)";
    corrupt(path, os.str());
  }
  VoxelGrid solid(res, min, size);
  std::vector<std::uint32_t> ground(static_cast<std::size_t>(size.x()) * size.y(), kEmpty);
  std::vector<int> ground_top(ground.size(), INT_MIN);
  std::size_t count = 0;
  forEachOccupiedLeaf(tree, [&](const Eigen::Vector3i& c, int side, const auto* node) {
    count += std::size_t(side) * side * side;
    for (int dz = 0; dz < side; ++dz) {
      const int k = c.z() + dz;
      const std::uint32_t col = color(node, k, top);
      for (int dy = 0; dy < side; ++dy)
        for (int dx = 0; dx < side; ++dx) {
          const int i = c.x() + dx, j = c.y() + dy;
          if (k >= 0) {
            solid.set(i, j, k, col);
            continue;
          }
          const std::size_t g = std::size_t(j - min.y()) * size.x() + (i - min.x());
          if (k > ground_top[g]) {
            ground_top[g] = k;
            ground[g] = col;
          }
        }
    }
  });
  return {
      World(std::move(solid), std::move(ground), std::filesystem::path(path).filename().string()),
      count};
}

}  // namespace

World::World(VoxelGrid solid, std::vector<std::uint32_t> ground, std::string name)
    : solid_(std::move(solid)), ground_(std::move(ground)), name_(std::move(name)) {
  if (solid_.minIndex().z() < 0)
    throw std::invalid_argument("World: solid voxels start at z >= 0; below is ground");
  if (ground_.size() != static_cast<std::size_t>(solid_.size().x()) * solid_.size().y())
    throw std::invalid_argument("World: one ground colour per xy column expected");
  file_voxels_ = solid_.occupiedCount() + groundCellCount() * kGroundLayers;
}

World World::load(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError("world file '" + path + "' does not exist");
  if (fs::is_directory(path, ec))
    throw InputError("world file '" + path + "' is a directory, expected a .ot or .bt file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("world file '" + path + "' cannot be opened for reading");
  const TreeHeader h = readHeader(in, path);
  // OctoMap's readers recurse on whatever bytes they get (a truncated or damaged file sends them
  // into unbounded recursion), so the tree's structure is checked here first, then handed over.
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (h.id == "ColorOcTree" || h.id == "OcTree") {
    const std::size_t nodes = checkTreeData(data, h.binary, h.id == "ColorOcTree" ? 8 : 5, path);
    if (h.size != 0 && nodes != h.size) {
      std::ostringstream os;
      os << "the header says " << h.size << " nodes but the data holds " << nodes
         << " (corrupt file)";
      corrupt(path, os.str());
    }
  }
  std::istringstream body(data);
  auto check = [&](const auto&) {
    if (body.fail()) corrupt(path, "the tree data cannot be read");
  };
  Loaded loaded = [&]() -> Loaded {
    if (h.id == "ColorOcTree" && !h.binary) {
      octomap::ColorOcTree tree(h.res);
      if (h.size > 0) tree.readData(body);
      check(tree);
      return worldFromTree(tree, h.res, path, [](const octomap::ColorOcTreeNode* n, int, int) {
        const auto c = n->getColor();
        return rgb(c.r, c.g, c.b);
      });
    }
    if (h.id == "OcTree") {
      octomap::OcTree tree(h.res);
      if (h.size > 0) {
        if (h.binary)
          tree.readBinaryData(body);
        else
          tree.readData(body);
      }
      check(tree);
      return worldFromTree(tree, h.res, path, [](const octomap::OcTreeNode*, int k, int top) {
        return k < 0 ? kUnsetGround : heightColor(top > 0 ? double(k) / top : 0.0);
      });
    }
    corrupt(path, "unsupported tree type '" + h.id + "' (" +
                      (h.binary ? "a .bt holds an OcTree" : "expected ColorOcTree or OcTree") +
                      ")");
  }();
  loaded.world.file_voxels_ = loaded.file_voxels;
  return std::move(loaded.world);
}

std::shared_ptr<const World> World::loadShared(const std::string& path) {
  return std::make_shared<const World>(load(path));
}

std::unique_ptr<octomap::ColorOcTree> World::toOcTree() const {
  auto tree = std::make_unique<ExactColorOcTree>(resolution());
  const float occ = tree->getClampingThresMaxLog();
  auto put = [&](int i, int j, int k, std::uint32_t c) {
    const octomap::OcTreeKey key(static_cast<octomap::key_type>(i + kKeyOffset),
                                 static_cast<octomap::key_type>(j + kKeyOffset),
                                 static_cast<octomap::key_type>(k + kKeyOffset));
    octomap::ColorOcTreeNode* n = tree->setNodeValue(key, occ, /*lazy_eval=*/true);
    n->setColor(static_cast<uint8_t>(red(c)), static_cast<uint8_t>(green(c)),
                static_cast<uint8_t>(blue(c)));
  };
  solid_.forEachOccupied(put);
  const Eigen::Vector3i& m = solid_.minIndex();
  for (int ly = 0; ly < solid_.size().y(); ++ly)
    for (int lx = 0; lx < solid_.size().x(); ++lx) {
      const std::uint32_t c = ground_[std::size_t(ly) * solid_.size().x() + lx];
      if (!occupied(c)) continue;
      for (int k = -kGroundLayers; k < 0; ++k) put(m.x() + lx, m.y() + ly, k, c);
    }
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

void World::save(const std::string& path) const {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".ot" && ext != ".bt")
    throw InputError("world file '" + path + "': expected a .ot (colours) or .bt name");
  // Written next to the target and renamed over it, so a reader (or a second writer) never sees
  // a half-written tree.
  const std::string partial = path + ".partial." + std::to_string(::getpid());
  bool written = false;
  if (ext == ".bt") {
    octomap::OcTree tree(resolution());
    const float occ = tree.getClampingThresMaxLog();
    auto put = [&](int i, int j, int k) {
      tree.setNodeValue(octomap::OcTreeKey(i + kKeyOffset, j + kKeyOffset, k + kKeyOffset), occ,
                        true);
    };
    solid_.forEachOccupied([&](int i, int j, int k, std::uint32_t) { put(i, j, k); });
    const Eigen::Vector3i& m = solid_.minIndex();
    for (int ly = 0; ly < solid_.size().y(); ++ly)
      for (int lx = 0; lx < solid_.size().x(); ++lx)
        if (occupied(ground_[std::size_t(ly) * solid_.size().x() + lx]))
          for (int k = -kGroundLayers; k < 0; ++k) put(m.x() + lx, m.y() + ly, k);
    tree.updateInnerOccupancy();
    written = tree.writeBinary(partial);
  } else {
    written = toOcTree()->write(partial);
  }
  std::error_code ec;
  if (written) std::filesystem::rename(partial, path, ec);
  if (!written || ec) {
    std::filesystem::remove(partial, ec);
    throw InputError("cannot write world file '" + path + "'");
  }
}

WorldBounds World::bounds() const {
  const double r = resolution();
  WorldBounds b;
  b.min_x = solid_.minIndex().x() * r;
  b.min_y = solid_.minIndex().y() * r;
  b.max_x = (solid_.minIndex().x() + solid_.size().x()) * r;
  b.max_y = (solid_.minIndex().y() + solid_.size().y()) * r;
  b.max_z = (solid_.minIndex().z() + solid_.size().z()) * r;
  return b;
}

bool World::insideXY(double x, double y) const {
  const WorldBounds b = bounds();
  return x >= b.min_x && x < b.max_x && y >= b.min_y && y < b.max_y;
}

std::size_t World::groundCellCount() const {
  return static_cast<std::size_t>(
      std::count_if(ground_.begin(), ground_.end(), [](std::uint32_t c) { return occupied(c); }));
}

bool World::solidAt(const Eigen::Vector3d& p) const {
  return occupied(solid_.get(solid_.indexOf(p.x()), solid_.indexOf(p.y()), solid_.indexOf(p.z())));
}

}  // namespace gnm::sim
