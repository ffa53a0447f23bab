#pragma once

#include <Eigen/Core>

#include <optional>

namespace capstan::engine {

/// The pull on a gripper of a slack DLO hanging from it to a fixed end
/// (a fixture holding the cable's end): the catenary of `length_m` between
/// `p_gripper` and `p_end` under `rho_g_N_per_m`, bending stiffness
/// neglected. Its horizontal part H points from the gripper towards the
/// end and its vertical part is H sinh of the slope at the gripper; the
/// gripper and the end carry the DLO's weight between them, the gripper the
/// more the lower the end (a free end hanging straight down carries none,
/// the gripper all of it). An end straight below or above (horizontal
/// distance under 0.1 mm) hangs the DLO in a U: the gripper carries
/// (length - rise) / 2 of it. Empty when the DLO could not hang slack
/// there (the chord as long as the DLO or longer: its pull is its unknown
/// tension) or the input is not finite or positive. Pure arithmetic: never
/// throws.
std::optional<Eigen::Vector3d> slackSpanPull(const Eigen::Vector3d& p_gripper, const Eigen::Vector3d& p_end,
                                             double length_m, double rho_g_N_per_m);

}  // namespace capstan::engine
