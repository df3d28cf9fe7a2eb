#include "server/rooms/clock.hpp"

#include <gtest/gtest.h>

namespace server::rooms {
namespace {

// 4 bars of 3 counts at 0.5 s per count: each bar 1.5 s; the score lasts 5.5 s.
Timeline timeline() {
  Timeline t;
  t.duration = 5.5;
  for (int b = 1; b <= 4; ++b) t.bars.push_back(proto::Bar{b, (b - 1) * 1.5, 1.5, 3});
  t.dancers = {proto::Dancer{"A", "Odette", {0.0, 1.0}}, proto::Dancer{"B", "Siegfried", {0.0}}};
  return t;
}

constexpr std::uint64_t kT0 = 1'700'000'000'000'000ull;
constexpr std::uint64_t s(double seconds) { return static_cast<std::uint64_t>(seconds * 1e6); }

TEST(Clock, StartsPausedAtZeroWithEveryDancer) {
  Clock c(timeline(), kT0);
  EXPECT_FALSE(c.state().playing);
  EXPECT_EQ(c.time_at(kT0 + s(10)), 0.0);
  EXPECT_EQ(c.state().dancers, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(c.chosen(), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(c.state().seq, 0u);
}

// The shared mode: a clock built from a row's state and a state applied elsewhere adopted.
TEST(Clock, AdoptsOnlyNewerStatesAndSaysWhenTheyJump) {
  Clock here(timeline(), kT0);
  Clock there(timeline(), here.state());  // as read back from the row
  there.apply(proto::ControlBody{proto::Play{}}, kT0 + s(1));
  bool jumped = true;
  ASSERT_TRUE(here.adopt(there.state(), kT0 + s(1), jumped));
  EXPECT_FALSE(jumped) << "play from where it was is no jump";
  EXPECT_EQ(here.state().seq, 1u);
  EXPECT_DOUBLE_EQ(here.time_at(kT0 + s(3)), there.time_at(kT0 + s(3)));
  EXPECT_DOUBLE_EQ(here.time_at(kT0 + s(3)), 2.0);
  EXPECT_FALSE(here.adopt(there.state(), kT0 + s(2), jumped)) << "the same seq again";
  const proto::RoomState old = here.state();
  there.apply(proto::ControlBody{proto::Seek{4.0, 0, 1.0}}, kT0 + s(2));
  ASSERT_TRUE(here.adopt(there.state(), kT0 + s(2), jumped));
  EXPECT_TRUE(jumped);
  EXPECT_FALSE(here.adopt(old, kT0 + s(2), jumped)) << "an older state is ignored";
  EXPECT_DOUBLE_EQ(here.time_at(kT0 + s(2)), 4.0);
}

TEST(Clock, PlayAdvancesAtTheTempoAndPauseHolds) {
  Clock c(timeline(), kT0);
  c.apply(proto::Play{}, kT0);
  EXPECT_TRUE(c.state().playing);
  EXPECT_DOUBLE_EQ(c.time_at(kT0 + s(1)), 1.0);
  c.apply(proto::Tempo{0.5}, kT0 + s(1));
  EXPECT_DOUBLE_EQ(c.state().time, 1.0);
  EXPECT_DOUBLE_EQ(c.time_at(kT0 + s(3)), 2.0);
  c.apply(proto::Pause{}, kT0 + s(3));
  EXPECT_DOUBLE_EQ(c.time_at(kT0 + s(100)), 2.0);
  EXPECT_EQ(c.state().seq, 3u);
  EXPECT_EQ(c.state().at_us, kT0 + s(3));
}

TEST(Clock, EveryControlIncreasesSeqEvenWithoutChange) {
  Clock c(timeline(), kT0);
  c.apply(proto::Pause{}, kT0);
  c.apply(proto::Pause{}, kT0);
  EXPECT_EQ(c.state().seq, 2u);
}

TEST(Clock, SeekByTimeAndByBarAndCount) {
  Clock c(timeline(), kT0);
  auto a = c.apply(proto::Seek{2.25, 0, 1.0}, kT0);
  EXPECT_TRUE(a.discontinuity);
  EXPECT_DOUBLE_EQ(c.state().time, 2.25);
  a = c.apply(proto::Seek{std::nullopt, 3, 2.5}, kT0);
  EXPECT_DOUBLE_EQ(c.state().time, 3.0 + 0.75);  // bar 3 at 3 s, count 2.5 = 1.5 counts later
  a = c.apply(proto::Seek{std::nullopt, 3, 2.5}, kT0);
  EXPECT_FALSE(a.discontinuity) << "the same place again continues";
}

TEST(Clock, PlayingStopsAtTheEndAndPlayStartsOver) {
  Clock c(timeline(), kT0);
  c.apply(proto::Play{}, kT0);
  EXPECT_DOUBLE_EQ(c.time_at(kT0 + s(9)), 5.5);
  EXPECT_TRUE(c.settle(kT0 + s(9)));
  EXPECT_FALSE(c.state().playing);
  EXPECT_FALSE(c.settle(kT0 + s(10)));
  const auto a = c.apply(proto::Play{}, kT0 + s(10));
  EXPECT_TRUE(a.discontinuity);
  EXPECT_DOUBLE_EQ(c.state().time, 0.0);
}

TEST(Clock, LoopWrapsInsideTheBars) {
  Clock c(timeline(), kT0);
  auto a = c.apply(proto::Loop{proto::LoopRange{2, 3}}, kT0);  // [1.5, 4.5)
  EXPECT_TRUE(a.discontinuity);
  EXPECT_DOUBLE_EQ(c.state().time, 1.5);
  c.apply(proto::Play{}, kT0);
  EXPECT_DOUBLE_EQ(c.time_at(kT0 + s(2)), 3.5);
  EXPECT_NEAR(c.time_at(kT0 + s(3.5)), 1.5 + 0.5, 1e-9);  // 5.0 wraps to 2.0
  EXPECT_FALSE(c.settle(kT0 + s(100))) << "a loop never ends";
  c.apply(proto::Loop{std::nullopt}, kT0 + s(3.5));
  EXPECT_FALSE(c.state().loop);
  EXPECT_NEAR(c.time_at(kT0 + s(4.0)), 2.5, 1e-9);
}

TEST(Clock, SeekOutsideTheLoopEndsIt) {
  Clock c(timeline(), kT0);
  c.apply(proto::Loop{proto::LoopRange{2, 2}}, kT0);
  c.apply(proto::Seek{0.5, 0, 1.0}, kT0);
  EXPECT_FALSE(c.state().loop);
  c.apply(proto::Loop{proto::LoopRange{1, 2}}, kT0);
  c.apply(proto::Seek{1.0, 0, 1.0}, kT0);
  EXPECT_TRUE(c.state().loop) << "a seek inside keeps it";
}

TEST(Clock, ChooseKeepsHelloOrderAndEffortIsStored) {
  Clock c(timeline(), kT0);
  auto a = c.apply(proto::Choose{{"B"}}, kT0);
  EXPECT_TRUE(a.discontinuity);
  EXPECT_EQ(c.chosen(), (std::vector<std::size_t>{1}));
  c.apply(proto::Choose{{"B", "A"}}, kT0);
  EXPECT_EQ(c.state().dancers, (std::vector<std::string>{"A", "B"}));
  c.apply(proto::Choose{{}}, kT0);
  EXPECT_TRUE(c.chosen().empty());
  proto::EffortOverride e;
  e.weight = -1.0;
  c.apply(proto::Effort{e}, kT0);
  EXPECT_EQ(c.state().effort, e);
}

TEST(Clock, EarlierTimestampsCountAsNoTime) {
  Clock c(timeline(), kT0);
  c.apply(proto::Play{}, kT0 + s(1));
  EXPECT_DOUBLE_EQ(c.time_at(kT0), 0.0);
}

}  // namespace
}  // namespace server::rooms
