#pragma once

#include "engine/model/dlo_graph.h"

#include <yaml-cpp/yaml.h>

#include <string>

namespace capstan::engine {

/// The graph as a YAML tree: its points (class, position, frame,
/// covariance, converged / fixed / held) and edges (length, tension, sag,
/// elasticity), in path order. graph.json, the run summaries and the
/// console's "Save graph" write it.
YAML::Node graphYaml(const DloGraph& graph);
/// The same as YAML text and as JSON text.
std::string graphYamlString(const DloGraph& graph);
std::string graphJsonString(const DloGraph& graph);

}  // namespace capstan::engine
