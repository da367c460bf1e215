#include "core/context_buffer.h"

#include <gtest/gtest.h>

namespace gnm {
namespace {

Frame frameAt(double t, std::uint64_t seq) {
  Frame f;
  f.stamp = t;
  f.sequence = seq;
  return f;
}

TEST(ContextBuffer, NotReadyUntilFull) {
  ContextBuffer buf(5, 0.25);
  for (int i = 0; i < 5; ++i) {
    buf.push(frameAt(i * 0.25, i));
    EXPECT_FALSE(buf.ready());
  }
  buf.push(frameAt(5 * 0.25, 5));
  ASSERT_TRUE(buf.ready());
  const auto ctx = *buf.context();
  ASSERT_EQ(ctx.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(ctx[i].sequence, static_cast<std::uint64_t>(i));
}

TEST(ContextBuffer, OldestFirstAndSlidesWithNewFrames) {
  ContextBuffer buf(2, 0.5);
  for (int i = 0; i < 10; ++i) buf.push(frameAt(i * 0.5, i));
  const auto ctx = *buf.context();
  ASSERT_EQ(ctx.size(), 3u);
  EXPECT_EQ(ctx[0].sequence, 7u);
  EXPECT_EQ(ctx[1].sequence, 8u);
  EXPECT_EQ(ctx[2].sequence, 9u);
  EXPECT_LE(buf.stored(), 5u);  // bounded memory
}

TEST(ContextBuffer, PicksFramesAtTheSpacingWhenFramesComeFaster) {
  ContextBuffer buf(3, 0.25);  // model spacing 4 Hz, camera at 20 Hz
  for (int i = 0; i <= 40; ++i) buf.push(frameAt(i * 0.05, i));
  const auto ctx = *buf.context();
  ASSERT_EQ(ctx.size(), 4u);
  EXPECT_EQ(ctx[3].sequence, 40u);
  EXPECT_EQ(ctx[2].sequence, 35u);
  EXPECT_EQ(ctx[1].sequence, 30u);
  EXPECT_EQ(ctx[0].sequence, 25u);
}

TEST(ContextBuffer, NotReadyAcrossAGapLargerThanHalfASpacing) {
  ContextBuffer buf(2, 0.25);
  buf.push(frameAt(0.0, 0));
  buf.push(frameAt(0.25, 1));
  buf.push(frameAt(1.0, 2));  // frames between 0.25 and 1.0 dropped
  EXPECT_FALSE(buf.ready());
  buf.push(frameAt(1.25, 3));
  buf.push(frameAt(1.5, 4));
  EXPECT_TRUE(buf.ready());
}

TEST(ContextBuffer, NearestFrameFillsASlotWithJitter) {
  ContextBuffer buf(2, 0.25);
  buf.push(frameAt(0.02, 0));
  buf.push(frameAt(0.24, 1));
  buf.push(frameAt(0.51, 2));
  const auto ctx = *buf.context();
  EXPECT_EQ(ctx[0].sequence, 0u);
  EXPECT_EQ(ctx[1].sequence, 1u);
  EXPECT_EQ(ctx[2].sequence, 2u);
}

TEST(ContextBuffer, AWiderToleranceFillsADroppedFramesSlotWithANeighbour) {
  ContextBuffer strict(2, 0.25), lenient(2, 0.25, 1.5);
  for (ContextBuffer* buf : {&strict, &lenient}) {
    buf->push(frameAt(0.0, 0));
    buf->push(frameAt(0.5, 2));  // the frame at 0.25 was dropped
  }
  EXPECT_FALSE(strict.ready());
  ASSERT_TRUE(lenient.ready());  // the middle slot takes a neighbour
  const auto ctx = *lenient.context();
  EXPECT_EQ(ctx[2].sequence, 2u);
  EXPECT_EQ(ctx[0].sequence, 0u);
  EXPECT_NEAR(ContextBuffer::span(ctx), 0.5, 1e-12);
}

TEST(ContextBuffer, OneFrameInFourDroppedStillGivesAContextNearlyEveryFrame) {
  ContextBuffer strict(5, 0.25), lenient(5, 0.25, 1.5);
  std::uint64_t state = 12345;  // a fixed LCG: the same drops every run
  int arrived = 0, strict_ready = 0, lenient_ready = 0;
  for (int i = 0; i < 400; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    if ((state >> 33) % 4 == 0) continue;  // dropped
    for (ContextBuffer* buf : {&strict, &lenient}) buf->push(frameAt(i * 0.25, i));
    ++arrived;
    strict_ready += strict.ready();
    lenient_ready += lenient.ready();
  }
  EXPECT_LT(strict_ready, arrived / 2);
  EXPECT_GT(lenient_ready, arrived * 85 / 100);
}

TEST(ContextBuffer, TimeGoingBackwardsRestarts) {
  ContextBuffer buf(1, 0.25);
  buf.push(frameAt(10.0, 0));
  buf.push(frameAt(10.25, 1));
  EXPECT_TRUE(buf.ready());
  buf.push(frameAt(1.0, 2));
  EXPECT_FALSE(buf.ready());
  EXPECT_EQ(buf.stored(), 1u);
}

TEST(ContextBuffer, ZeroContextIsTheNewestFrame) {
  ContextBuffer buf(0, 0.25);
  EXPECT_FALSE(buf.ready());
  buf.push(frameAt(3.0, 7));
  ASSERT_TRUE(buf.ready());
  EXPECT_EQ(buf.context()->at(0).sequence, 7u);
}

TEST(ContextBuffer, RejectsBadParameters) {
  EXPECT_THROW(ContextBuffer(-1, 0.25), std::invalid_argument);
  EXPECT_THROW(ContextBuffer(5, 0.0), std::invalid_argument);
  EXPECT_THROW(ContextBuffer(5, 0.25, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace gnm
