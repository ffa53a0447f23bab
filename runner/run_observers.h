#pragma once

#include "engine/record/run_log_writer.h"
#include "engine/run/run_driver.h"
#include "eval/contact_scorer.h"

#include <array>
#include <vector>

namespace capstan::runner {

/// The run log as an observer: each tick's row, with the scorer's error of
/// the active estimate beside it (NaN without a truth). Added after the scorer.
class RunLogObserver : public engine::RunObserver {
 public:
  RunLogObserver(engine::RunLogWriter& log, const eval::ContactScorer& scorer) : log_(log), scorer_(scorer) {}
  void onSnapshot(const engine::Snapshot& s) override { log_.write(s, scorer_.activeErrorMm(s)); }

 private:
  engine::RunLogWriter& log_;
  const eval::ContactScorer& scorer_;
};

/// The active estimate's error per tick: t [s] and x y z [mm], NaN while no
/// converged contact is estimated (the paper's Figs. 7 and 8). Added after
/// the scorer.
class ErrorTrace : public engine::RunObserver {
 public:
  ErrorTrace(const eval::ContactScorer& scorer, std::vector<std::array<double, 4>>& out) : scorer_(scorer), out_(out) {}
  void onSnapshot(const engine::Snapshot& s) override;

 private:
  const eval::ContactScorer& scorer_;
  std::vector<std::array<double, 4>>& out_;
};

}  // namespace capstan::runner
