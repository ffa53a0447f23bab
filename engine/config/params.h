#pragma once

#include "engine/control/differential_ik.h"
#include "engine/control/hybrid_controller.h"
#include "engine/estimation/estimator_params.h"
#include "engine/model/model_params.h"

#include <string>

namespace capstan::engine {

class YamlMap;

/// Every fixed parameter of a run, as one value (a run is reproducible from
/// scenario, params and seed). Sections of resources/params/default.yaml.
struct Params {
  ModelParams model;          ///< `model:`
  EstimatorParams estimator;  ///< `estimator:`
  PipelineParams pipeline;    ///< `pipeline:`
  HybridGains controller;     ///< `controller:`
  IkParams ik;                ///< `ik:`
  double max_tcp_speed_m_s = 0.10;   ///< `controller.max_tcp_speed_m_s`: TCP speed limit [m/s].
  double max_tcp_rate_rad_s = 0.8;   ///< `controller.max_tcp_rate_rad_s`: TCP angular rate limit [rad/s].
};

/// Loads a params file. Every field of every section is required and checked
/// (range, type); an unknown key or a bad value throws ConfigError naming the
/// file, the field, the line and the value.
Params loadParams(const std::string& file);
/// The same from YAML text; `name` stands for the file in messages.
Params parseParams(const std::string& text, const std::string& name);
/// Reads the sections from an opened map (for files that embed params).
Params readParams(YamlMap& root);
/// The path of resources/params/default.yaml of this build.
std::string defaultParamsPath();
/// Writes params as YAML that loadParams reads back.
std::string toYamlString(const Params& params);

}  // namespace capstan::engine
