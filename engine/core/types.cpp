#include "engine/core/types.h"

namespace capstan::engine {

std::string_view toString(FeatureClass c) {
  switch (c) {
    case FeatureClass::kGripper: return "G";
    case FeatureClass::kUnilateral: return "U";
    case FeatureClass::kBilateral: return "B";
    case FeatureClass::kFullyConstrained: return "F";
  }
  return "?";
}

bool parseFeatureClass(std::string_view text, FeatureClass* out) {
  struct Name { std::string_view a, b; FeatureClass c; };
  static constexpr Name kNames[] = {
      {"G", "gripper", FeatureClass::kGripper},
      {"U", "unilateral", FeatureClass::kUnilateral},
      {"B", "bilateral", FeatureClass::kBilateral},
      {"F", "fully_constrained", FeatureClass::kFullyConstrained},
      {"F", "fixture", FeatureClass::kFullyConstrained},
  };
  for (const auto& n : kNames) {
    if (text == n.a || text == n.b) {
      *out = n.c;
      return true;
    }
  }
  return false;
}

}  // namespace capstan::engine
