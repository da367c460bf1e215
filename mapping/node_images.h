#pragma once

#include <cstddef>
#include <filesystem>
#include <list>
#include <opencv2/core.hpp>
#include <string>
#include <unordered_map>

#include "mapping/map_node.h"

namespace gnm {

// The images of a map's nodes, loaded from the map directory on first use and kept in a bounded
// cache (least recently used goes first). Images put() in directly (tests, a recorder's frames)
// stay in memory. A missing or unreadable file is an InputError naming it.
class NodeImages {
 public:
  // About 115 MB of 160x120 frames.
  static constexpr std::size_t kDefaultCapacity = 2048;

  // `map_dir` may be empty for an in-memory map.
  explicit NodeImages(std::filesystem::path map_dir = {}, std::size_t capacity = kDefaultCapacity);

  // The node's BGR image, by its relative file name in the map directory (a shared header:
  // cheap to copy, do not write into it).
  cv::Mat get(const MapNode& node);
  // Keeps `image` for `node` in memory, never evicted.
  void put(const MapNode& node, const cv::Mat& image);
  void forget(const MapNode& node);

  const std::filesystem::path& mapDir() const { return map_dir_; }
  std::size_t cached() const { return cache_.size() + pinned_.size(); }

 private:
  std::filesystem::path map_dir_;
  std::size_t capacity_;
  std::unordered_map<std::string, cv::Mat> pinned_;
  std::list<std::string> lru_;  // most recent first
  struct Entry {
    cv::Mat image;
    std::list<std::string>::iterator position;
  };
  std::unordered_map<std::string, Entry> cache_;
};

}  // namespace gnm
