#include "eval/campaign.h"

#include "engine/io/json.h"
#include "eval/strict_score.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace capstan::eval {

YAML::Node toYaml(const RunRecord& r) {
  YAML::Node n;
  n["scenario"] = r.scenario;
  n["family"] = r.family;
  n["seed"] = r.seed;
  n["success"] = r.success;
  n["modes"] = YAML::Node(YAML::NodeType::Sequence);
  for (const auto& m : r.modes) n["modes"].push_back(m);
  n["details"] = YAML::Node(YAML::NodeType::Sequence);
  for (const auto& d : r.details) n["details"].push_back(d);
  n["sim_s"] = r.sim_s;
  n["wall_s"] = r.wall_s;
  for (const auto& [k, v] : r.drawn) n["drawn"][k] = v;
  n["elements"] = YAML::Node(YAML::NodeType::Sequence);
  for (const auto& e : r.elements) {
    YAML::Node en;
    en["element"] = e.element;
    en["true_class"] = e.true_class;
    en["class"] = e.cls;
    en["matched"] = e.matched;
    for (double x : e.error_surface_mm) en["error_surface_mm"].push_back(x);
    for (double x : e.error_centre_mm) en["error_centre_mm"].push_back(x);
    n["elements"].push_back(en);
  }
  return n;
}

RunRecord runRecordFromYaml(const YAML::Node& n) {
  RunRecord r;
  r.scenario = n["scenario"].as<std::string>();
  r.family = n["family"].as<std::string>();
  r.seed = n["seed"].as<unsigned>();
  r.success = n["success"].as<bool>();
  for (const auto& m : n["modes"]) r.modes.push_back(m.as<std::string>());
  for (const auto& d : n["details"]) r.details.push_back(d.as<std::string>());
  r.sim_s = n["sim_s"].as<double>();
  r.wall_s = n["wall_s"].as<double>();
  if (n["drawn"]) {
    for (const auto& kv : n["drawn"]) r.drawn[kv.first.as<std::string>()] = kv.second.as<double>();
  }
  for (const auto& en : n["elements"]) {
    RunRecord::Element e;
    e.element = en["element"].as<std::string>();
    e.true_class = en["true_class"].as<std::string>();
    e.cls = en["class"].as<std::string>();
    e.matched = en["matched"].as<bool>();
    for (int k = 0; k < 3; ++k) e.error_surface_mm[k] = en["error_surface_mm"][k].as<double>();
    for (int k = 0; k < 3; ++k) e.error_centre_mm[k] = en["error_centre_mm"][k].as<double>();
    r.elements.push_back(e);
  }
  return r;
}

std::array<double, 2> wilson95(int k, int n) {
  if (n <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054, p = static_cast<double>(k) / n, z2n = z * z / n;
  const double centre = (p + 0.5 * z2n) / (1.0 + z2n);
  const double half = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / (1.0 + z2n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

namespace {

std::string pct(double x) {
  char b[16];
  std::snprintf(b, sizeof b, "%.0f %%", 100.0 * x);
  return b;
}

std::string num(double x, const char* f = "%.2f") {
  if (!std::isfinite(x)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

}  // namespace

std::string writeCampaignReport(const std::vector<RunRecord>& runs, const std::string& out_dir, const YAML::Node& about) {
  YAML::Node root;
  root["about"] = about;
  root["runs"] = static_cast<int>(runs.size());
  std::ostringstream md;
  md << "# Capstan campaign\n\n" << runs.size()
     << " runs, strict scoring (a run succeeds only with the pipeline done, one point of the right class per "
        "expected contact within 10 mm of its surface beyond the cable radius, all converged, none extra).\n\n";
  for (const char* key : {"knowledge", "world", "estimator", "motion"}) {
    if (about[key]) md << (key == std::string("knowledge") ? "" : "; ") << key << ": " << about[key].as<std::string>();
  }
  if (about["knowledge"]) md << "\n\n";
  // Success per family.
  std::map<std::string, std::pair<int, int>> fam;  // family -> (successes, runs)
  for (const auto& r : runs) {
    auto& f = fam[r.family];
    f.first += r.success ? 1 : 0;
    ++f.second;
  }
  int all_ok = 0;
  for (const auto& r : runs) all_ok += r.success ? 1 : 0;
  fam["all"] = {all_ok, static_cast<int>(runs.size())};
  md << "## Success per family (95 % Wilson interval)\n\n| family | runs | succeeded | rate | 95 % interval |\n|---|---|---|---|---|\n";
  for (const auto& [name, f] : fam) {
    const auto ci = wilson95(f.first, f.second);
    YAML::Node n;
    n["runs"] = f.second;
    n["succeeded"] = f.first;
    n["rate"] = f.second ? static_cast<double>(f.first) / f.second : 0.0;
    n["wilson95"].push_back(ci[0]);
    n["wilson95"].push_back(ci[1]);
    root["families"][name] = n;
    md << "| " << name << " | " << f.second << " | " << f.first << " | "
       << pct(f.second ? static_cast<double>(f.first) / f.second : 0.0) << " | " << pct(ci[0]) << " - " << pct(ci[1])
       << " |\n";
  }
  // Failure modes.
  md << "\n## Failure modes (runs with each; a run may have several)\n\n| mode | runs |\n|---|---|\n";
  for (FailureMode m : kFailureModes) {
    const std::string name(toString(m));
    int count = 0;
    for (const auto& r : runs) count += std::count(r.modes.begin(), r.modes.end(), name) > 0 ? 1 : 0;
    root["failure_modes"][name] = count;
    md << "| " << name << " | " << count << " |\n";
  }
  // Errors per class and axis over the matched elements.
  md << "\n## Error per class and axis over the matched contacts [mm]\n\n"
        "Against the contacted surface (the paper's truth), and the DLO's centre line beside it.\n\n"
        "| class | contacts | surface median x y z | surface p90 x y z | centre-line median x y z | centre-line p90 x y z |\n"
        "|---|---|---|---|---|---|\n";
  for (const std::string cls : {"U", "B", "F"}) {
    std::array<std::vector<double>, 3> surf, cent;
    for (const auto& r : runs) {
      for (const auto& e : r.elements) {
        if (e.true_class != cls || !e.matched || e.error_surface_mm[0] < 0) continue;
        for (int k = 0; k < 3; ++k) {
          surf[k].push_back(e.error_surface_mm[k]);
          cent[k].push_back(e.error_centre_mm[k]);
        }
      }
    }
    YAML::Node c;
    c["contacts"] = static_cast<int>(surf[0].size());
    std::string row[4];
    for (int k = 0; k < 3; ++k) {
      const double sm = quantile(surf[k], 0.5), s9 = quantile(surf[k], 0.9), cm = quantile(cent[k], 0.5),
                   c9 = quantile(cent[k], 0.9);
      for (auto [key, val] : {std::pair{"surface_median_mm", sm}, std::pair{"surface_p90_mm", s9},
                              std::pair{"centre_median_mm", cm}, std::pair{"centre_p90_mm", c9}}) {
        c[key].push_back(std::isfinite(val) ? YAML::Node(val) : YAML::Node(YAML::NodeType::Null));
      }
      row[0] += (k ? " " : "") + num(sm, "%.1f");
      row[1] += (k ? " " : "") + num(s9, "%.1f");
      row[2] += (k ? " " : "") + num(cm, "%.1f");
      row[3] += (k ? " " : "") + num(c9, "%.1f");
    }
    root["errors"][cls] = c;
    md << "| " << cls << " | " << surf[0].size() << " | " << row[0] << " | " << row[1] << " | " << row[2] << " | "
       << row[3] << " |\n";
  }
  // Success against each drawn parameter, in quartile bins.
  std::set<std::string> keys;
  for (const auto& r : runs) {
    for (const auto& kv : r.drawn) keys.insert(kv.first);
  }
  if (!keys.empty()) {
    md << "\n## Success against each drawn parameter (quartile bins of the runs that drew it)\n\n"
          "Plotted beside this file (capstan-run with the GUI's plotting): success_vs_<parameter>.png, and each "
          "matched contact's error against it, error_vs_<parameter>.png.\n\n"
          "| parameter | bin 1 | bin 2 | bin 3 | bin 4 |\n|---|---|---|---|---|\n";
  }
  for (const auto& key : keys) {
    std::vector<std::pair<double, bool>> xs;
    for (const auto& r : runs) {
      const auto it = r.drawn.find(key);
      if (it != r.drawn.end()) xs.emplace_back(it->second, r.success);
    }
    std::sort(xs.begin(), xs.end());
    md << "| " << key;
    for (int b = 0; b < 4; ++b) {
      const std::size_t lo = xs.size() * b / 4, hi = xs.size() * (b + 1) / 4;
      int ok = 0;
      for (std::size_t i = lo; i < hi; ++i) ok += xs[i].second ? 1 : 0;
      YAML::Node bn;
      if (hi > lo) {
        bn["from"] = xs[lo].first;
        bn["to"] = xs[hi - 1].first;
      }
      bn["runs"] = static_cast<int>(hi - lo);
      bn["succeeded"] = ok;
      root["by_parameter"][key].push_back(bn);
      md << " | " << (hi > lo ? num(xs[lo].first, "%.3g") + "-" + num(xs[hi - 1].first, "%.3g") + ": " +
                                    std::to_string(ok) + "/" + std::to_string(hi - lo)
                              : "-");
    }
    md << " |\n";
  }
  // Every failed run with its reasons.
  md << "\n## Failed runs\n\n";
  for (const auto& r : runs) {
    if (r.success) continue;
    md << "- " << r.scenario << " seed " << r.seed << ":";
    for (const auto& d : r.details) md << " " << d << ";";
    md << "\n";
  }
  std::filesystem::create_directories(out_dir);
  writeFileAtomically(out_dir + "/summary.json", engine::toJson(root) + "\n");
  writeFileAtomically(out_dir + "/summary.md", md.str());
  return md.str();
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace capstan::eval
