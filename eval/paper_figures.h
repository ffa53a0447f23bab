#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>

namespace capstan::eval {

/// The paper's simulated mean |error| per axis x y z [mm] (Fig. 6, METHOD.md
/// section 8) of one configuration ("config1" .. "config5") and contact
/// (1-based, in the scenario's order); nullopt for any other.
std::optional<Eigen::Vector3d> paperSimulatedErrorMm(const std::string& config, int contact);

}  // namespace capstan::eval
