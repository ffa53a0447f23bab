// capstan-run eval, generate and merge: campaigns over scenarios, strict
// scoring and reports (eval/), generated cells (sim/scenario_generator).
// About 400 lines: the three commands' orchestration (threads, progress,
// files); the scoring, statistics and generation live in eval/ and sim/.
#include "app/run_options.h"
#ifdef CAPSTAN_WITH_PLOTS
#include "app/run_plots.h"
#endif

#include "engine/io/config_error.h"
#include "engine/io/json.h"
#include "eval/campaign.h"
#include "eval/paper_figures.h"
#include "sim/pipeline_run.h"
#include "sim/scenario_generator.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

namespace capstan::app::cli {
namespace {

// The family a scenario belongs to: a generated cell's by its name, the
// paper's configurations "paper".
std::string familyOf(const std::string& name) {
  if (name.rfind("config", 0) == 0) return "paper";
  const auto us = name.find('_');
  if (us != std::string::npos && sim::parseCellFamily(name.substr(0, us))) return name.substr(0, us);
  return "other";
}

// What a campaign keeps of a run (eval::RunRecord).
eval::RunRecord recordOf(const sim::Scenario& sc, unsigned seed, const runner::RunResult& r) {
  eval::RunRecord rec;
  rec.scenario = sc.name;
  rec.family = familyOf(sc.name);
  rec.seed = seed;
  rec.sim_s = r.sim_s;
  rec.wall_s = r.wall_s;
  rec.success = r.judged && r.verdict.success;
  if (!r.judged) {
    rec.modes.push_back("pipeline_failed");
    rec.details.push_back("no truth to score against");
  }
  for (const auto& f : r.verdict.failures) {
    const std::string m(eval::toString(f.mode));
    if (std::find(rec.modes.begin(), rec.modes.end(), m) == rec.modes.end()) rec.modes.push_back(m);
    rec.details.push_back(m + ": " + f.detail);
  }
  for (const auto& e : r.verdict.elements) {
    eval::RunRecord::Element el;
    el.element = e.obstacle + "/" + e.element;
    el.true_class = std::string(engine::toString(e.true_class));
    el.matched = e.matched;
    el.cls = e.matched ? std::string(engine::toString(e.cls)) : "";
    for (int k = 0; k < 3; ++k) {
      el.error_surface_mm[k] = e.error_surface_m[k] < 0 ? -1.0 : e.error_surface_m[k] * 1e3;
      el.error_centre_mm[k] = e.error_centre_m[k] < 0 ? -1.0 : e.error_centre_m[k] * 1e3;
    }
    rec.elements.push_back(el);
  }
  // The drawn parameters (the report's success against each).
  rec.drawn["cable_length_m"] = sc.cable.length_m;
  rec.drawn["cable_diameter_mm"] = sc.cable.diameter_m * 1e3;
  rec.drawn["bending_stiffness_Nm2"] = sc.cable.bending_stiffness_Nm2;
  rec.drawn["mass_per_length_kg_per_m"] = sc.cable.mass_per_length_kg_per_m;
  rec.drawn["friction_mu"] = sc.cable.friction_mu;
  rec.drawn["force_noise_N"] = sc.sensor.force_noise_N;
  rec.drawn["desired_tension_N"] = sc.desired_tension_N;
  double r_sum = 0.0;
  int n_posts = 0;
  for (const auto& ob : sc.obstacles) {
    if (ob.type == sim::ObstacleSpec::Type::kFixture) continue;
    r_sum += ob.radius_m;
    ++n_posts;
  }
  if (n_posts) rec.drawn["post_radius_mm"] = 1e3 * r_sum / n_posts;
  rec.drawn["obstacles"] = static_cast<double>(sc.obstacles.size());
  return rec;
}

// The report's plots beside it (with the GUI built; a build without Qt
// writes the tables only and says so).
void writeReportPlots(const std::vector<eval::RunRecord>& records, const std::string& dir) {
#ifdef CAPSTAN_WITH_PLOTS
  const auto files = writeCampaignPlots(records, dir);
  std::printf("\nplots: %zu PNGs in %s (success_vs_*.png, error_vs_*.png)\n", files.size(), dir.c_str());
#else
  std::printf("\nplots: none (capstan-run was built without the GUI's plotting); the report's tables have the figures\n");
  (void)records;
  (void)dir;
#endif
}

// A run's log files (the CSV, its meta data and error plot); its summary is kept.
void removeRunLogs(const std::string& base) {
  std::error_code ec;
  for (const char* ext : {".mcap", ".csv", ".meta.json", "_error.png"}) std::filesystem::remove(base + ext, ec);
}

}  // namespace

// capstan-run eval: N runs per scenario on J threads, summary.json / .md.
int evaluate(const Options& o) {
  const engine::Params params = loadRunParams(o);
  std::vector<sim::Scenario> scenarios;
  for (const auto& f : o.scenarios) {
    scenarios.push_back(sim::loadScenario(f));
    if (o.ideal_world) sim::makeIdealWorld(scenarios.back());
  }
  const auto kind = estimatorKind(o);
  const unsigned seed0 = o.seed.value_or(1);
  struct Job { size_t scenario; unsigned seed; runner::RunResult result; };
  // Every run of the campaign, in a fixed order; a shard i/N takes every
  // N-th from the i-th (deterministic, so N machines split it without talking).
  std::vector<Job> all_jobs, jobs;
  for (size_t s = 0; s < scenarios.size(); ++s) {
    for (int e = 0; e < o.experiments; ++e) all_jobs.push_back({s, seed0 + static_cast<unsigned>(e), {}});
  }
  for (size_t k = 0; k < all_jobs.size(); ++k) {
    if (static_cast<int>(k % static_cast<size_t>(o.shards)) == o.shard - 1) jobs.push_back(all_jobs[k]);
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<size_t> next{0}, finished{0};
  size_t failed_so_far = 0;  // under print
  std::mutex print;
  auto worker = [&] {
    for (size_t i = next++; i < jobs.size(); i = next++) {
      Job& j = jobs[i];
      j.result = sim::runPipeline(scenarios[j.scenario], params, j.seed, kind, o.out + "/runs", 150.0, knowledgeOf(o));
      // As the strict verdict matched them (the per-contact table's books,
      // keyed at detection, can give two points on a slot to one post: a run
      // said SUCCESS with "1 of 2 contacts classified right").
      int right = 0, converged = 0;
      for (const auto& e : j.result.verdict.elements) {
        right += e.matched && e.cls == e.true_class ? 1 : 0;
        converged += e.matched && e.converged ? 1 : 0;
      }
      const bool success = j.result.judged && j.result.verdict.success;
      if (success && o.keep_logs == "failed" && !j.result.log_base.empty()) {
        removeRunLogs(j.result.log_base);
        j.result.log_base.clear();  // no plot either
      }
      std::string modes;
      for (const auto& f : j.result.verdict.failures) {
        const std::string m(eval::toString(f.mode));
        if (modes.find(m) == std::string::npos) modes += (modes.empty() ? "" : ", ") + m;
      }
      const std::lock_guard<std::mutex> lock(print);
      failed_so_far += success ? 0 : 1;
      const size_t done = ++finished;
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double left = elapsed / static_cast<double>(done) * static_cast<double>(jobs.size() - done);
      std::fprintf(stderr,
                   "[%zu/%zu] %s seed %u: %s (%s), %d of %zu contacts classified right, %d converged (%.1f s simulated, "
                   "%.1f s wall); %zu failed so far, about %.0f s left\n",
                   done, jobs.size(), j.result.scenario.c_str(), j.seed, success ? "SUCCESS" : "FAILED",
                   success ? (j.result.pipeline_ok ? "pipeline done" : "?")
                           : (modes + (j.result.failure.empty() ? "" : "; " + j.result.failure)).c_str(),
                   right, j.result.verdict.elements.size(), converged, j.result.sim_s, j.result.wall_s, failed_so_far, left);
    }
  };
  std::vector<std::thread> threads;
  for (int k = 0; k < std::max(1, o.jobs); ++k) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  for (const auto& j : jobs) plotRun(j.result);  // Qt on the main thread
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  bool all_ok = true;
  std::vector<std::string> failures;  // why the evaluation exits 1
  YAML::Node root;
  std::ostringstream md;
  md << "# Capstan evaluation\n\nEstimator: " << o.estimator << "; motion: " << engine::toString(params.pipeline.motion) << "; " << o.experiments
     << " experiments per scenario (seeds " << seed0 << ".." << seed0 + o.experiments - 1 << "); wall " << wall
     << " s.\nError: mean |p_hat - p_true| per axis from convergence until the contact is fixed, then the mean over "
        "the experiments that converged [mm]; the truth is the mean of the DLO's point at the contact over that same "
        "window; beside it, against the running mean of that point since it was first touched (README).\n\n"
     << "| scenario | contact | true | classified | converged | ours x y z [mm] | paper sim x y z [mm] | within paper |"
        " ours, running-mean truth |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (size_t s = 0; s < scenarios.size(); ++s) {
    YAML::Node sn;
    sn["name"] = scenarios[s].name;
    std::vector<const runner::RunResult*> runs;
    for (const auto& j : jobs) {
      if (j.scenario == s) runs.push_back(&j.result);
    }
    const size_t n_contacts = runs.empty() ? 0 : runs.front()->contacts.size();
    for (size_t c = 0; c < n_contacts; ++c) {
      YAML::Node cn;
      cn["index"] = static_cast<int>(c + 1);
      const std::string truth_class(engine::toString(runs.front()->contacts[c].true_class));
      cn["obstacle"] = runs.front()->contacts[c].obstacle + "/" + runs.front()->contacts[c].element;
      cn["true_class"] = truth_class;
      Eigen::Vector3d err = Eigen::Vector3d::Zero(), err_running = Eigen::Vector3d::Zero();
      int converged = 0, right = 0;
      double conv_s = 0.0;
      std::string classes;
      for (const auto* r : runs) {
        const auto& rc = r->contacts[c];
        cn["classified"].push_back(rc.classified);
        classes += (classes.empty() ? "" : " ") + rc.classified;
        right += rc.classified == truth_class ? 1 : 0;
        if (rc.converged && rc.mean_abs_error_m.minCoeff() >= 0.0) {
          ++converged;
          err += rc.mean_abs_error_m;
          err_running += rc.running_truth_error_m;
          conv_s += rc.convergence_s;
        }
      }
      if (converged > 0) {
        err /= converged;
        err_running /= converged;
        conv_s /= converged;
      }
      // null where no experiment converged (no error to average).
      for (int k = 0; k < 3; ++k) {
        cn["mean_abs_error_mm"].push_back(converged ? YAML::Node(err[k] * 1e3) : YAML::Node(YAML::NodeType::Null));
        cn["mean_abs_error_running_truth_mm"].push_back(converged ? YAML::Node(err_running[k] * 1e3)
                                                                  : YAML::Node(YAML::NodeType::Null));
      }
      const auto paper = eval::paperSimulatedErrorMm(scenarios[s].name, static_cast<int>(c + 1));
      if (paper) {
        for (int k = 0; k < 3; ++k) cn["paper_sim_mm"].push_back((*paper)[k]);
      }
      cn["converged"] = converged;
      cn["convergence_s"] = converged ? YAML::Node(conv_s) : YAML::Node(YAML::NodeType::Null);
      sn["contacts"].push_back(cn);
      const bool within = paper && converged > 0 && ((err * 1e3).array() <= paper->array()).all();
      all_ok = all_ok && right == static_cast<int>(runs.size()) && converged == static_cast<int>(runs.size());
      const std::string who = scenarios[s].name + " contact " + std::to_string(c + 1) + " (" + cn["obstacle"].as<std::string>() + ")";
      if (right < static_cast<int>(runs.size())) {
        failures.push_back(who + ": classified " + truth_class + " in " + std::to_string(right) + " of " +
                           std::to_string(runs.size()) + " runs (" + classes + ")");
      }
      if (converged < static_cast<int>(runs.size())) {
        failures.push_back(who + ": converged in " + std::to_string(converged) + " of " + std::to_string(runs.size()) + " runs");
      }
      // Three figures, or "never converged" where no experiment converged.
      const auto mm3 = [converged](const Eigen::Vector3d& e_m) {
        if (converged == 0) return std::string("never converged");
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.1f %.1f %.1f", e_m.x() * 1e3, e_m.y() * 1e3, e_m.z() * 1e3);
        return std::string(buf);
      };
      char row[400];
      std::snprintf(row, sizeof row, "| %s | %zu (%s) | %s | %s | %d/%zu | %s | %s | %s | %s |\n",
                    scenarios[s].name.c_str(), c + 1, cn["obstacle"].as<std::string>().c_str(), truth_class.c_str(),
                    classes.c_str(), converged, runs.size(), mm3(err).c_str(),
                    paper ? (std::to_string(paper->x()).substr(0, 3) + " " + std::to_string(paper->y()).substr(0, 3) +
                             " " + std::to_string(paper->z()).substr(0, 3)).c_str()
                          : "-",
                    within ? "yes" : "no", mm3(err_running).c_str());
      md << row;
    }
    root["scenarios"].push_back(sn);
  }
  root["estimator"] = o.estimator;
  root["motion"] = std::string(engine::toString(params.pipeline.motion));
  root["experiments"] = o.experiments;
  root["seeds"] = YAML::Node(YAML::NodeType::Sequence);
  for (int k = 0; k < o.experiments; ++k) root["seeds"].push_back(seed0 + static_cast<unsigned>(k));
  root["wall_s"] = wall;
  std::filesystem::create_directories(o.out);
  std::ofstream(o.out + "/summary.json") << engine::toJson(root) << "\n";
  std::ofstream(o.out + "/summary.md") << md.str();
  std::printf("%s", md.str().c_str());
  // Strict scoring: this shard's runs, written atomically for merge, and
  // (one shard) the campaign report.
  std::vector<eval::RunRecord> records;
  YAML::Node shard;
  shard["format"] = "capstan-eval-shard 1";
  shard["shard"] = o.shard;
  shard["shards"] = o.shards;
  shard["knowledge"] = std::string(sim::toString(knowledgeOf(o)));
  shard["world"] = o.ideal_world ? "ideal" : "as stated";
  shard["estimator"] = o.estimator;
  shard["motion"] = std::string(engine::toString(params.pipeline.motion));
  for (size_t k = 0; k < all_jobs.size(); ++k) {
    YAML::Node jn;
    jn["index"] = static_cast<int>(k);
    jn["scenario"] = scenarios[all_jobs[k].scenario].name;
    jn["seed"] = all_jobs[k].seed;
    shard["campaign"].push_back(jn);
  }
  shard["runs"] = YAML::Node(YAML::NodeType::Sequence);
  for (const auto& j : jobs) {
    records.push_back(recordOf(scenarios[j.scenario], j.seed, j.result));
    shard["runs"].push_back(eval::toYaml(records.back()));
    if (!records.back().success) {
      all_ok = false;
      failures.push_back(records.back().scenario + " seed " + std::to_string(j.seed) + ": " +
                         (records.back().details.empty() ? "failed" : records.back().details.front()));
    }
  }
  std::filesystem::create_directories(o.out + "/shards");
  const std::string shard_file =
      o.out + "/shards/shard-" + std::to_string(o.shard) + "-of-" + std::to_string(o.shards) + ".json";
  eval::writeFileAtomically(shard_file, engine::toJson(shard) + "\n");
  YAML::Node about;
  about["knowledge"] = shard["knowledge"];
  about["world"] = shard["world"];
  about["estimator"] = o.estimator;
  about["motion"] = shard["motion"];
  about["experiments"] = o.experiments;
  about["first_seed"] = seed0;
  about["shard"] = std::to_string(o.shard) + "/" + std::to_string(o.shards);
  const std::string report = eval::writeCampaignReport(records, o.out + "/report", about);
  std::printf("\n%s", report.c_str());
  writeReportPlots(records, o.out + "/report");
  std::printf("\nsummary: %s/summary.json, %s/summary.md (Fig. 6 table); strict report: %s/report/summary.md; "
              "shard results: %s; per-run logs (%s) in %s/runs\n",
              o.out.c_str(), o.out.c_str(), o.out.c_str(), shard_file.c_str(),
              o.keep_logs == "all" ? "all runs" : "failed runs only", o.out.c_str());
  std::fflush(stdout);  // the reasons come after the table
  for (const auto& f : failures) std::fprintf(stderr, "FAIL: %s\n", f.c_str());
  return all_ok ? 0 : 1;
}

// capstan-run generate: N scenarios of a family that pass the screen.
int generate(const Options& o) {
  const sim::CellFamily family = *sim::parseCellFamily(o.family);
  const unsigned seed = o.seed.value_or(1);
  std::filesystem::create_directories(o.out);
  std::vector<std::string> kept;
  std::vector<std::pair<std::string, std::string>> dropped;
  std::mutex m;
  std::atomic<int> next{0};
  std::atomic<bool> enough{false};
  auto worker = [&] {
    while (!enough) {
      const int index = next++;
      if (index > 20 * o.count) break;  // a family that cannot be screened in stops
      sim::Scenario sc = sim::generateCell(family, seed, index);
      const std::string text = sim::scenarioYaml(sc);
      std::string why;
      try {
        sim::parseScenario(text, sc.name + ".yaml");  // the loader's checks
        if (!o.no_screen) {
          const sim::ScreenResult r = sim::screenCell(sc, o.params);
          if (!r.passed) why = r.why;
        }
      } catch (const engine::ConfigError& e) {
        why = e.what();
      }
      const std::lock_guard<std::mutex> lock(m);
      if (!why.empty()) {
        dropped.emplace_back(sc.name, why);
        std::fprintf(stderr, "generate: %s dropped: %s\n", sc.name.c_str(), why.c_str());
        continue;
      }
      if (static_cast<int>(kept.size()) >= o.count) continue;
      eval::writeFileAtomically(o.out + "/" + sc.name + ".yaml", text);
      kept.push_back(sc.name);
      std::fprintf(stderr, "generate: %s kept (%zu of %d)\n", sc.name.c_str(), kept.size(), o.count);
      if (static_cast<int>(kept.size()) >= o.count) enough = true;
    }
  };
  std::vector<std::thread> threads;
  for (int k = 0; k < std::max(1, o.jobs); ++k) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  YAML::Node n;
  n["family"] = o.family;
  n["seed"] = seed;
  n["kept"] = static_cast<int>(kept.size());
  n["dropped"] = static_cast<int>(dropped.size());
  for (const auto& [name, why] : dropped) {
    YAML::Node d;
    d["scenario"] = name;
    d["why"] = why;
    n["dropped_cells"].push_back(d);
  }
  eval::writeFileAtomically(o.out + "/generated.json", engine::toJson(n) + "\n");
  std::printf("generate %s: %zu cells kept in %s, %zu dropped by the screen (%s/generated.json says why)\n",
              o.family.c_str(), kept.size(), o.out.c_str(), dropped.size(), o.out.c_str());
  return static_cast<int>(kept.size()) == o.count ? 0 : 1;
}

// capstan-run merge: the shards' results as one campaign report, naming the
// runs of shards that are missing.
int merge(const Options& o) {
  std::vector<eval::RunRecord> records;
  std::set<int> seen_shards;
  int shards = 0;
  YAML::Node campaign, first;
  for (const auto& dir : o.inputs) {
    const std::filesystem::path sd = std::filesystem::path(dir) / "shards";
    if (!std::filesystem::is_directory(sd)) throw engine::ConfigError(dir, "shards", "no shards/ folder: not an eval --out folder");
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(sd)) {
      if (e.path().extension() == ".json") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      YAML::Node n;
      try {
        n = YAML::LoadFile(f);
      } catch (const std::exception& e) {
        throw engine::ConfigError(f, "", std::string("not a shard result: ") + e.what());
      }
      if (!n["format"] || n["format"].as<std::string>() != "capstan-eval-shard 1") {
        throw engine::ConfigError(f, "format", "not capstan-eval-shard 1");
      }
      const int i = n["shard"].as<int>(), of = n["shards"].as<int>();
      if (shards == 0) {
        shards = of;
        campaign = n["campaign"];
        first = n;
      } else if (of != shards) {
        throw engine::ConfigError(f, "shards", std::to_string(of) + " shards, the others " + std::to_string(shards));
      }
      if (!seen_shards.insert(i).second) throw engine::ConfigError(f, "shard", std::to_string(i) + " given twice");
      for (const auto& r : n["runs"]) records.push_back(eval::runRecordFromYaml(r));
    }
  }
  if (shards == 0) throw engine::ConfigError(o.inputs.front(), "shards", "no shard result found");
  // The campaign's order, whatever the shards' (the same report from 1 or N shards).
  std::map<std::pair<std::string, unsigned>, int> order;
  for (const auto& j : campaign) order[{j["scenario"].as<std::string>(), j["seed"].as<unsigned>()}] = j["index"].as<int>();
  std::sort(records.begin(), records.end(), [&](const auto& a, const auto& b) {
    return order[{a.scenario, a.seed}] < order[{b.scenario, b.seed}];
  });
  std::vector<std::string> missing;
  for (const auto& j : campaign) {
    const int k = j["index"].as<int>();
    if (!seen_shards.count(k % shards + 1)) {
      missing.push_back(j["scenario"].as<std::string>() + " seed " + std::to_string(j["seed"].as<unsigned>()) +
                        " (shard " + std::to_string(k % shards + 1) + "/" + std::to_string(shards) + ")");
    }
  }
  YAML::Node about;
  about["knowledge"] = first["knowledge"];
  if (first["world"]) about["world"] = first["world"];
  about["estimator"] = first["estimator"];
  about["motion"] = first["motion"];
  about["shards"] = shards;
  about["shards_merged"] = static_cast<int>(seen_shards.size());
  about["missing_runs"] = YAML::Node(YAML::NodeType::Sequence);
  for (const auto& m : missing) about["missing_runs"].push_back(m);
  const std::string report = eval::writeCampaignReport(records, o.out, about);
  std::printf("%s", report.c_str());
  writeReportPlots(records, o.out);
  if (!missing.empty()) {
    std::printf("\n%zu runs missing (their shards gave no result):\n", missing.size());
    for (const auto& m : missing) std::printf("- %s\n", m.c_str());
  }
  std::printf("\nreport: %s/summary.json, %s/summary.md (%zu runs from %zu of %d shards)\n", o.out.c_str(),
              o.out.c_str(), records.size(), seen_shards.size(), shards);
  return missing.empty() ? 0 : 1;
}

}  // namespace capstan::app::cli
