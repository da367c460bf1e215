#include "core/context_buffer.h"

#include <cmath>
#include <stdexcept>

namespace gnm {

ContextBuffer::ContextBuffer(int context_size, double spacing, double slot_tolerance)
    : context_size_(context_size), spacing_(spacing), slot_tolerance_(slot_tolerance) {
  if (context_size < 0) throw std::invalid_argument("ContextBuffer: context_size must be >= 0");
  if (!(spacing > 0)) throw std::invalid_argument("ContextBuffer: spacing must be > 0 seconds");
  if (!(slot_tolerance > 0 && slot_tolerance <= 2))
    throw std::invalid_argument("ContextBuffer: slot_tolerance must be in (0, 2] spacings");
}

void ContextBuffer::push(const Frame& frame) {
  if (!frames_.empty() && frame.stamp < frames_.back().stamp) {
    // Time went backwards (a restarted driver or a replayed file): old context is meaningless.
    frames_.clear();
  }
  frames_.push_back(frame);
  // Keep the tolerance's margin beyond the oldest slot so that slot can pick its nearest frame.
  const double keep_after = frame.stamp - (context_size_ + slot_tolerance_ + 0.5) * spacing_;
  while (frames_.size() > 1 && frames_.front().stamp < keep_after) frames_.pop_front();
}

void ContextBuffer::clear() { frames_.clear(); }

std::optional<std::vector<Frame>> ContextBuffer::context() const {
  if (frames_.empty()) return std::nullopt;
  const double newest = frames_.back().stamp;
  const double tolerance = slot_tolerance_ * spacing_ + 1e-9;
  // The frames must reach back the whole context, whatever the tolerance: a neighbour may stand
  // in for a dropped frame, not for the time before the first one.
  if (newest - frames_.front().stamp < (context_size_ - 0.5) * spacing_ - 1e-9) return std::nullopt;
  std::vector<Frame> out(context_size_ + 1);
  for (int slot = 0; slot <= context_size_; ++slot) {
    const double target = newest - (context_size_ - slot) * spacing_;
    const Frame* best = nullptr;
    double best_gap = tolerance;
    for (const Frame& f : frames_) {
      const double gap = std::abs(f.stamp - target);
      if (gap <= best_gap) {
        best_gap = gap;
        best = &f;
      }
    }
    if (best == nullptr) return std::nullopt;
    out[slot] = *best;
  }
  return out;
}

}  // namespace gnm
