#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace capstan::hardware {

using SteadyClock = std::chrono::steady_clock;

/// Health counters of one incoming stream (an EGM arm or a Net F/T sensor).
struct StreamStats {
  std::string name;              ///< "egm right", "ft left", ...
  std::uint64_t received = 0;    ///< datagrams accepted.
  std::uint64_t malformed = 0;   ///< undecodable, short or incomplete: dropped.
  std::uint64_t foreign = 0;     ///< from an address other than the configured peer: dropped.
  std::uint64_t out_of_order = 0;  ///< sequence number not after the last: dropped.
  std::uint64_t gaps = 0;        ///< sequence numbers skipped (lost datagrams).
  std::uint64_t status_errors = 0;  ///< records flagged by the device (Net F/T status word).
  std::uint64_t restarts = 0;    ///< the sequence started over after a silence (the device restarted).
  double rate_hz = 0.0;          ///< accepted datagrams per second, over the last second.
  double age_s = -1.0;           ///< since the last accepted datagram (-1: none yet).
  std::uint32_t last_sequence = 0;

  /// Lost over sent: gaps / (received + gaps).
  double lossRatio() const {
    const double total = static_cast<double>(received + gaps);
    return total > 0 ? static_cast<double>(gaps) / total : 0.0;
  }
};

/// Sequence bookkeeping shared by both clients: accepts a number strictly
/// after the last (modulo 2^32), counts what was skipped. After a silence
/// longer than kRestartSilence the device may have restarted its count (an
/// EGM session or a Net F/T box starts over at 1): then any number is taken
/// as the new start.
class SequenceTracker {
 public:
  static constexpr double kRestartSilence_s = 0.25;
  /// True when `seq` is new; counts gaps and out-of-order into stats.
  bool accept(std::uint32_t seq, StreamStats& stats, SteadyClock::time_point now) {
    if (started_ && std::chrono::duration<double>(now - last_time_).count() > kRestartSilence_s) {
      const auto diff = static_cast<std::int32_t>(seq - last_);
      if (diff <= 0) ++stats.restarts;
      started_ = diff > 0;  // a silence with the count going on is a gap, not a restart
    }
    last_time_ = now;
    if (started_) {
      const auto diff = static_cast<std::int32_t>(seq - last_);
      if (diff <= 0) {
        ++stats.out_of_order;
        return false;
      }
      stats.gaps += static_cast<std::uint64_t>(diff - 1);
    }
    started_ = true;
    last_ = seq;
    stats.last_sequence = seq;
    return true;
  }
  void reset() { started_ = false; }

 private:
  bool started_ = false;
  std::uint32_t last_ = 0;
  SteadyClock::time_point last_time_{};
};

/// Accepted datagrams per second over a sliding one-second window.
class RateMeter {
 public:
  void tick(SteadyClock::time_point now) {
    if (count_ == 0) window_start_ = now;
    ++count_;
    const double span = std::chrono::duration<double>(now - window_start_).count();
    if (span >= 1.0) {
      rate_hz_ = (count_ - 1) / span;
      count_ = 1;
      window_start_ = now;
    }
  }
  double rate() const { return rate_hz_; }

 private:
  SteadyClock::time_point window_start_{};
  long count_ = 0;
  double rate_hz_ = 0.0;
};

}  // namespace capstan::hardware
