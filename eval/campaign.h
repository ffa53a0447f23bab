#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace capstan::eval {

/// One run of a campaign as the report needs it: compact, so a shard's
/// results of thousands of runs stay small, and readable back (merge).
struct RunRecord {
  std::string scenario;                 ///< its name.
  std::string family;                   ///< the generator's family, "paper" for config1..5, else "other".
  unsigned seed = 0;
  bool success = false;
  std::vector<std::string> modes;       ///< its failure modes (FailureMode names), each once.
  std::vector<std::string> details;     ///< what each failure was.
  double sim_s = 0.0, wall_s = 0.0;
  std::map<std::string, double> drawn;  ///< the cell's drawn parameters (cable_length_m, ...).
  struct Element {
    std::string element, true_class, cls;  ///< cls "" when unmatched.
    bool matched = false;
    std::array<double, 3> error_surface_mm{-1, -1, -1};
    std::array<double, 3> error_centre_mm{-1, -1, -1};
  };
  std::vector<Element> elements;
};

YAML::Node toYaml(const RunRecord& r);
RunRecord runRecordFromYaml(const YAML::Node& n);

/// The Wilson score interval of k successes in n at 95 % [lo, hi]; [0, 1] for n = 0.
std::array<double, 2> wilson95(int k, int n);
/// The q-quantile (0..1) of values by linear interpolation; NaN when empty.
double quantile(std::vector<double> values, double q);

/// The campaign's report from its runs: success rate per family with its
/// Wilson interval, the error median and 90th percentile per class and axis
/// (against the contacted surface, and the centre line beside it), the count
/// of each failure mode, and success against each drawn parameter (in
/// quartile bins). Written as `summary.json` and `summary.md` into out_dir;
/// returns the markdown.
std::string writeCampaignReport(const std::vector<RunRecord>& runs, const std::string& out_dir, const YAML::Node& about);

/// Writes text to path atomically (a temporary file renamed over it): a
/// killed writer leaves the old file or none, never half of one.
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace capstan::eval
