#pragma once

#include "engine/model/dlo_graph.h"
#include "engine/primitives/primitive.h"

#include <map>
#include <memory>
#include <string>

namespace capstan::engine {

/// Builds primitive A..E from named values, as the console's buttons and the
/// scripted sessions ask for them. Keys (all optional): arm_left (1 left,
/// 0 right), direction0..2, distance_m, speed_m_s, back_and_forth,
/// angle_deg, speed_deg_s, tension_N (default `default_tension_N`), target
/// (a feature point's index in the graph). C and E act on the target or the
/// last contact of the graph, D on the target or its fixture. Returns nullptr
/// with the reason in *why when the type is unknown, the graph lacks the
/// point it needs, the target does not exist or is of the wrong class, the
/// tension is above `max_tension_N`, or a distance, speed or angle is out of
/// range (refused, never clamped).
std::unique_ptr<Primitive> makePrimitive(char type, const std::map<std::string, double>& values,
                                         const DloGraph& graph, double default_tension_N, double max_tension_N,
                                         std::string* why);

}  // namespace capstan::engine
