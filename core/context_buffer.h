#pragma once

#include <deque>
#include <optional>
#include <vector>

#include "core/frame.h"

namespace gnm {

// Keeps recent frames and hands out the model's temporal context: the newest frame plus
// `context_size` earlier ones spaced `spacing` seconds apart, oldest first. Frames may arrive
// faster than the spacing or drop out; each slot takes the frame nearest its target time, and
// the context is not ready while any slot is further than half a spacing from its target.
class ContextBuffer {
 public:
  ContextBuffer(int context_size, double spacing);

  void push(const Frame& frame);
  void clear();

  bool ready() const { return context().has_value(); }
  // context_size + 1 frames, oldest first, the newest last; nullopt while not ready.
  std::optional<std::vector<Frame>> context() const;

  int contextSize() const { return context_size_; }
  double spacing() const { return spacing_; }
  std::size_t stored() const { return frames_.size(); }
  const Frame* newest() const { return frames_.empty() ? nullptr : &frames_.back(); }

 private:
  int context_size_;
  double spacing_;
  std::deque<Frame> frames_;
};

}  // namespace gnm
