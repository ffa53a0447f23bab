#pragma once

#include "sim/scenario.h"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace capstan::sim {

/// The families of generated cells (docs/reference.md "Generated cells"
/// gives every range).
enum class CellFamily {
  kPegs,     ///< 1 to 4 unilateral pegs ahead of or behind the cable, two met at once included.
  kHook,     ///< a one-peg hook (a slot), yaw 60 to 120 deg, gap 8 to 20 mm, the cable lowered into it.
  kTwoSlot,  ///< a two-peg hook: two slots w apart along the cable.
  kFixture,  ///< one cable end clamped beyond either gripper with 1 to 10 cm of slack, low or high, near or far.
  kMixed,    ///< a hook and 1 or 2 pegs.
};
/// "pegs", "hook", "two-slot", "fixture", "mixed".
std::string_view toString(CellFamily f);
std::optional<CellFamily> parseCellFamily(std::string_view name);
constexpr CellFamily kCellFamilies[] = {CellFamily::kPegs, CellFamily::kHook, CellFamily::kTwoSlot,
                                        CellFamily::kFixture, CellFamily::kMixed};

/// One cell of a family, drawn from its documented distributions with the
/// random stream of (seed, index); named "<family>_<seed>_<index>". Always
/// a scenario the loader accepts (its fields checked the same way).
Scenario generateCell(CellFamily family, unsigned seed, int index);

/// The scenario as YAML that loadScenario reads back into an equal scenario.
std::string scenarioYaml(const Scenario& scenario);

/// The screen a generated cell must pass before it is kept: under a plain
/// search motion (A lowering the taut cable to the search height, then
/// forward, back and forward again by the search's reach; for a fixture,
/// B moving the gripper beyond which it is away from the other, as the
/// fixture check does) with the engine told the world, the cable touches
/// every post of every expected obstacle (a fixture pulls the mover by more
/// than the fixture check's threshold). Before any motion, every hook's
/// slot must be wider across the straight cable's path than the cable is
/// thick (a narrower one the cable lies on, stop 49).
struct ScreenResult {
  bool passed = false;
  std::string why;  ///< which element was never touched, or what went wrong.
};
ScreenResult screenCell(const Scenario& scenario, const std::string& params_file);

}  // namespace capstan::sim
