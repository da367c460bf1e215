#pragma once

#include <deque>
#include <optional>
#include <vector>

#include "core/frame.h"

namespace gnm {

// Keeps recent frames and hands out the model's temporal context: the newest frame plus
// `context_size` earlier ones spaced `spacing` seconds apart, oldest first. Frames may arrive
// faster than the spacing or drop out; each slot takes the frame nearest its target time, and
// the context is not ready while any slot is further than `slot_tolerance` spacings from its
// target. At half a spacing a context has exactly one frame per period; at 1.5 a dropped frame's
// slot takes a neighbour's (as the authors' deployment, which takes the last frames received),
// so a camera that loses one frame in four still gives a context nearly every frame.
class ContextBuffer {
 public:
  ContextBuffer(int context_size, double spacing, double slot_tolerance = 0.5);

  void push(const Frame& frame);
  void clear();

  bool ready() const { return context().has_value(); }
  // context_size + 1 frames, oldest first, the newest last; nullopt while not ready.
  std::optional<std::vector<Frame>> context() const;

  int contextSize() const { return context_size_; }
  double spacing() const { return spacing_; }
  // Seconds from the oldest to the newest frame of a context (context_size spacings when none
  // was dropped).
  static double span(const std::vector<Frame>& context) {
    return context.empty() ? 0.0 : context.back().stamp - context.front().stamp;
  }
  std::size_t stored() const { return frames_.size(); }
  const Frame* newest() const { return frames_.empty() ? nullptr : &frames_.back(); }

 private:
  int context_size_;
  double spacing_;
  double slot_tolerance_;
  std::deque<Frame> frames_;
};

}  // namespace gnm
