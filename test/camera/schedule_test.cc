// CaptureSchedule: cycles every period from the first; an overrun skips slots, never bursts.
#include <gtest/gtest.h>

#include <stdexcept>

#include "shoal/camera/schedule.h"

namespace shoal::camera {
namespace {

TEST(CaptureSchedule, CyclesFollowEachOtherByOnePeriodFromTheFirst) {
  CaptureSchedule s(0.2, 10.0);
  EXPECT_DOUBLE_EQ(s.next_s(), 10.0);
  s.advance(10.05);  // the cycle took 50 ms
  EXPECT_DOUBLE_EQ(s.next_s(), 10.2);
  s.advance(10.21);
  EXPECT_DOUBLE_EQ(s.next_s(), 10.4);
  EXPECT_EQ(s.skipped(), 0u);
}

TEST(CaptureSchedule, ACycleThatOverrunsStartsTheNextAtOnceAndSkipsTheSlotsBehind) {
  CaptureSchedule s(0.2, 0.0);
  s.advance(0.25);  // overran slot 0.2 by 50 ms: that slot starts at once
  EXPECT_DOUBLE_EQ(s.next_s(), 0.2);
  EXPECT_EQ(s.skipped(), 0u);
  s.advance(0.95);  // slot 0.2's cycle ended at 0.95: 0.4 and 0.6 are behind, 0.8 starts now
  EXPECT_NEAR(s.next_s(), 0.8, 1e-12);
  EXPECT_EQ(s.skipped(), 2u);
}

TEST(CaptureSchedule, APeriodMustBePositive) {
  EXPECT_THROW(CaptureSchedule(0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(CaptureSchedule(-0.2, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::camera
