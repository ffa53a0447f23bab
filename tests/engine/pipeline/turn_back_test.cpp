// TurnBack (engine/pipeline/motion_port.h): a move stops before the tension
// limit once, and after that only once the tension was relieved.

#include "engine/pipeline/motion_port.h"

#include "engine/primitives/coordinated_move.h"
#include "fake_port.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace capstan::engine {
namespace {

struct Rig {
  Rig() : params(test::defaultParams()), port(scene.graph(params.model)) {
    CoordinatedMoveParams a;
    a.distance_m = 1.0;
    a.speed_m_s = 0.01;
    a.tension_N = 2.0;
    port.run(std::make_unique<CoordinatedMove>(a));
    port.tick(scene.straight());
  }
  /// The scene's pull at `ratio` of the safety limit.
  TickContext at(double ratio) {
    TickContext c = scene.straight();
    limits.max_tension_N = std::max(c.f_R_B.norm(), c.f_L_B.norm()) / ratio;
    c.safety = &limits;
    return c;
  }
  test::Scene scene;
  Params params;
  test::FakePort port;
  SafetyLimits limits;
};

constexpr double kLevel = 0.85;  // the default turn_back_fraction

TEST(TurnBack, AfterItFiredOneTickUnderTheLevelDoesNotRearmIt) {
  Rig r;
  ASSERT_TRUE(r.port.active() && r.port.active()->running());
  TurnBack tb(true);
  EXPECT_FALSE(tb.due(r.at(0.80), r.port, kLevel));
  EXPECT_TRUE(tb.due(r.at(0.90), r.port, kLevel));
  EXPECT_FALSE(tb.due(r.at(0.90), r.port, kLevel));  // once
  // The next leg starts at the level: noise under it and back over it is
  // not a second turn-back.
  EXPECT_FALSE(tb.due(r.at(0.84), r.port, kLevel));
  EXPECT_FALSE(tb.due(r.at(0.90), r.port, kLevel));
  // Relieved by the band (0.1 of the limit), it is armed again.
  EXPECT_FALSE(tb.due(r.at(kLevel - TurnBack::kRearmBand - 0.01), r.port, kLevel));
  EXPECT_TRUE(tb.due(r.at(0.90), r.port, kLevel));
}

TEST(TurnBack, AFreshOneArmsUnderTheLevelItself) {
  Rig r;
  TurnBack tb(false);
  EXPECT_FALSE(tb.due(r.at(0.90), r.port, kLevel));  // a move may start near it
  EXPECT_FALSE(tb.due(r.at(0.84), r.port, kLevel));
  EXPECT_TRUE(tb.due(r.at(0.90), r.port, kLevel));
}

TEST(TurnBack, ALowTurnBackLevelStillRearmsAtHalfOfIt) {
  Rig r;
  TurnBack tb(true);
  const double level = 0.15;  // the band alone would put the re-arm level at 0.05, half of it is 0.075
  EXPECT_TRUE(tb.due(r.at(0.18), r.port, level));
  EXPECT_FALSE(tb.due(r.at(0.10), r.port, level));  // under the level, over half of it
  EXPECT_FALSE(tb.due(r.at(0.18), r.port, level));
  EXPECT_FALSE(tb.due(r.at(0.06), r.port, level));  // under half of it (over the band's 0.05): armed
  EXPECT_TRUE(tb.due(r.at(0.18), r.port, level));
}

}  // namespace
}  // namespace capstan::engine
