// The run log's /ticks blocks (engine/io/tick_block.h): what is written
// reads back within half a quantum, delta orders and joint widths included;
// a damaged message is one error naming its byte and field, never a crash.
#include "engine/io/tick_block.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace capstan::engine::tick_block {
namespace {

constexpr std::uint32_t kTicks = 40;

double value(std::size_t series, int tick, int k) {
  // A smooth part (what delta coding is for) and a rough one (noise).
  return 0.3 * std::sin(0.05 * tick + series + k) + 1e-3 * std::cos(7.1 * tick * (k + 1)) - 0.2 * k;
}

void fill(Group& g, const std::vector<Series>& spec, int joints) {
  for (std::size_t s = 0; s < spec.size(); ++s) {
    const int width = spec[s].width > 0 ? spec[s].width : joints;
    for (std::uint32_t t = 0; t < kTicks; ++t) {
      for (int k = 0; k < width; ++k) g.values[s].push_back(value(s, static_cast<int>(t), k));
    }
  }
}

Block sample(int joints = 7) {
  Block b = emptyBlock(2);
  b.first_tick = 1234;
  b.ticks = kTicks;
  fill(b.top, topSeries(), joints);
  fill(b.right, armSeries(), joints);
  fill(b.left, armSeries(), joints);
  fill(b.engine, engineSeries(), joints);
  for (Group& t : b.truth) fill(t, truthSeries(), joints);
  b.pipeline_state = {{0, "fixture check"}, {17, "search, leg 1"}};
  b.primitive = {{0, ""}, {3, "A"}};
  return b;
}

void expectWithinHalfAQuantum(const Group& a, const Group& b, const std::vector<Series>& spec, const char* what) {
  ASSERT_EQ(a.values.size(), b.values.size()) << what;
  for (std::size_t s = 0; s < spec.size(); ++s) {
    ASSERT_EQ(a.values[s].size(), b.values[s].size()) << what << "." << spec[s].name;
    for (std::size_t i = 0; i < a.values[s].size(); ++i) {
      ASSERT_NEAR(a.values[s][i], b.values[s][i], 0.5 * spec[s].quantum + 4e-16 * std::abs(a.values[s][i])) << what << "." << spec[s].name << "[" << i << "]";
    }
  }
}

TEST(TickBlock, WhatIsWrittenReadsBackWithinHalfAQuantum) {
  for (int joints : {7, 6}) {
    const Block in = sample(joints);
    const Block out = decode(encode(in));
    EXPECT_EQ(out.first_tick, 1234u);
    EXPECT_EQ(out.ticks, kTicks);
    expectWithinHalfAQuantum(in.top, out.top, topSeries(), "top");
    expectWithinHalfAQuantum(in.right, out.right, armSeries(), "right");
    expectWithinHalfAQuantum(in.left, out.left, armSeries(), "left");
    expectWithinHalfAQuantum(in.engine, out.engine, engineSeries(), "engine");
    ASSERT_EQ(out.truth.size(), 2u);
    for (int k = 0; k < 2; ++k) expectWithinHalfAQuantum(in.truth[k], out.truth[k], truthSeries(), "truth");
    EXPECT_EQ(out.right.values[4].size(), kTicks * static_cast<std::size_t>(joints)) << "the joints' width is the arm's";
    ASSERT_EQ(out.pipeline_state.size(), 2u);
    EXPECT_EQ(out.pipeline_state[1].tick, 17u);
    EXPECT_EQ(out.pipeline_state[1].text, "search, leg 1");
    EXPECT_EQ(out.primitive[1].text, "A");
  }
}

// On the real cell an arm has no joints until its first EGM message: its
// blocks carry none, and read back with none.
TEST(TickBlock, AnArmWithoutJointsYetReadsBackWithNone) {
  const Block in = sample(0);
  EXPECT_TRUE(in.right.values[4].empty());
  const Block out = decode(encode(in));
  EXPECT_TRUE(out.right.values[4].empty());
  EXPECT_TRUE(out.left.values[5].empty());
  expectWithinHalfAQuantum(in.engine, out.engine, engineSeries(), "engine");
}

TEST(TickBlock, ValuesOnTheGridReadBackExactlyAndSmoothOnesCostLittle) {
  Block b = sample();
  // The time on its grid (4 ms ticks), whatever the delta order does to it.
  for (std::uint32_t t = 0; t < kTicks; ++t) b.top.values[0][t] = 20.0 + 0.004 * t;
  const Block out = decode(encode(b));
  for (std::uint32_t t = 0; t < kTicks; ++t) EXPECT_NEAR(out.top.values[0][t], 20.0 + 0.004 * t, 1e-12);
  // A time series on its grid is a few bytes a block, not one per tick.
  Block flat = emptyBlock(0);
  flat.ticks = kTicks;
  fill(flat.top, topSeries(), 7);
  fill(flat.right, armSeries(), 7);
  fill(flat.left, armSeries(), 7);
  fill(flat.engine, engineSeries(), 7);
  const std::size_t rough = encode(flat).size();
  for (std::uint32_t t = 0; t < kTicks; ++t) flat.top.values[0][t] = 0.004 * t;
  EXPECT_LT(encode(flat).size(), rough - kTicks) << "order 2: a constant step is zeros";
}

TEST(TickBlock, NonFiniteValuesBecomeZeroAndHugeOnesAreClamped) {
  Block b = sample();
  b.engine.values[2][0] = std::nan("");
  b.engine.values[2][1] = INFINITY;
  b.right.values[2][0] = 1e300;
  const Block out = decode(encode(b));
  EXPECT_EQ(out.engine.values[2][0], 0.0);
  EXPECT_EQ(out.engine.values[2][1], 0.0);
  EXPECT_GT(out.right.values[2][0], 1e13);  // clamped to 2^62 counts of 10 uN, finite
  EXPECT_TRUE(std::isfinite(out.right.values[2][0]));
}

TEST(TickBlock, EveryCutOfAMessageIsOneErrorNamingItsByteNeverACrash) {
  const std::string m = encode(sample());
  int refused = 0;
  for (std::size_t n = 0; n < m.size(); ++n) {
    try {
      (void)decode(std::string_view(m).substr(0, n));
    } catch (const std::invalid_argument& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find("byte "), std::string::npos) << e.what();
    }
  }
  // A cut that ends between two top-level fields can still be whole for the
  // fields before it; every other one is refused.
  EXPECT_GT(refused, static_cast<int>(m.size()) * 9 / 10);
  // Flipped bytes: an error or a block, never a crash or an out-of-bounds read.
  for (std::size_t i = 0; i < m.size(); i += 7) {
    std::string bad = m;
    bad[i] = static_cast<char>(bad[i] ^ 0x5a);
    try {
      (void)decode(bad);
    } catch (const std::invalid_argument&) {
    }
  }
}

TEST(TickBlock, ASeriesOfTheWrongLengthOrAMissingOneIsNamed) {
  Block b = sample();
  b.right.values[2].resize(b.right.values[2].size() - 3);  // force: one tick short
  try {
    (void)decode(encode(b));
    FAIL() << "a short series was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("right.force"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("for 40 ticks of 3"), std::string::npos) << e.what();
  }
  Block c = sample();
  c.engine.values[1].clear();  // estimate_valid missing
  try {
    (void)decode(encode(c));
    FAIL() << "a missing series was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("engine.estimate_valid is missing"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)decode(std::string("\x08\x01", 2)), std::invalid_argument);  // first_tick only: no ticks
}

TEST(TickBlock, TheLayoutNamesEverySeriesWithItsQuantumAndOrder) {
  const std::string layout = layoutJson();
  for (const char* key : {"\"time\":", "\"right.force\":", "\"left.q\":", "\"engine.p\":", "\"truth[].surface_now\":"}) {
    EXPECT_NE(layout.find(key), std::string::npos) << key;
  }
  EXPECT_NE(layout.find("\"width\":\"joints\""), std::string::npos);
  EXPECT_NE(layout.find("\"delta_order\":2"), std::string::npos);
  // The descriptor set names the file and every message type.
  const std::string& fds = descriptorSet();
  for (const char* name : {"capstan/tick_block.proto", "TickBlock", "ArmTicks", "EngineTicks", "TruthTicks", "TextChange", "proto3"}) {
    EXPECT_NE(fds.find(name), std::string::npos) << name;
  }
}

}  // namespace
}  // namespace capstan::engine::tick_block
