#include "app/hw_check.h"

#include "engine/control/robot_model.h"
#include "engine/hardware/hardware_backend.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

namespace capstan::app {

int hwCheck(const std::string& file, double duration_s) {
  const hardware::HardwareConfig hw = hardware::loadHardwareConfig(file);
  const auto robot = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  hardware::HardwareBackend backend(hw, robot);
  std::string error;
  if (!backend.connect(error)) {
    std::fprintf(stderr, "hw-check: %s\n", error.c_str());
    return 2;
  }
  std::printf("hw-check: %s for %.1f s; listening for EGM on ports %u (right) and %u (left); nothing moves\n",
              file.c_str(), duration_s, backend.egmPort(engine::Arm::kRight), backend.egmPort(engine::Arm::kLeft));
  const auto t0 = std::chrono::steady_clock::now();
  engine::Measurement m, last_good;
  long ticks = 0, fault_ticks = 0;
  std::string first_fault;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < duration_s) {
    m = backend.read();
    backend.write(engine::Command::zero());  // zero velocity: the reference is where the arm is
    ++ticks;
    if (m.status == engine::BackendStatus::kOk) last_good = m;
    if (m.status == engine::BackendStatus::kFault) {
      ++fault_ticks;
      if (first_fault.empty()) first_fault = m.status_text;
    }
  }
  const auto stats = backend.streamStats();
  backend.stop();

  std::vector<std::string> failing;
  std::printf("\n%-10s %9s %8s %7s %10s %8s %12s %9s\n", "stream", "rate_Hz", "loss_%", "gaps", "malformed", "foreign",
              "out_of_order", "age_ms");
  for (const auto& s : stats) {
    const bool egm = s.name.rfind("egm", 0) == 0;
    const double want = hw.control_rate_hz;
    std::string why;
    if (s.received == 0) {
      why = "nothing received";
    } else if (s.rate_hz < 0.9 * want) {
      why = "rate " + std::to_string(static_cast<int>(s.rate_hz)) + " Hz below " +
            std::to_string(static_cast<int>(0.9 * want)) + " Hz";
    } else if (s.lossRatio() > 0.01) {
      why = "loss above 1 %";
    } else if (s.age_s > (egm ? hw.egm_missed_cycles / want : hw.ft_timeout_s)) {
      why = "silent at the end";
    } else if (s.status_errors > 0) {
      why = std::to_string(s.status_errors) + " records with a status error";
    }
    char age[32] = "-";
    if (s.age_s >= 0) std::snprintf(age, sizeof(age), "%.1f", s.age_s * 1e3);
    std::printf("%-10s %9.1f %8.3f %7llu %10llu %8llu %12llu %9s  %s\n", s.name.c_str(), s.rate_hz,
                100.0 * s.lossRatio(), static_cast<unsigned long long>(s.gaps),
                static_cast<unsigned long long>(s.malformed), static_cast<unsigned long long>(s.foreign),
                static_cast<unsigned long long>(s.out_of_order), age, why.empty() ? "ok" : why.c_str());
    if (!why.empty()) failing.push_back(s.name + ": " + why);
  }
  constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
  // The last healthy reading, or the last one at all when there was none.
  const engine::Measurement& shown = last_good.right.q_rad.size() > 0 ? last_good : m;
  for (const auto* arm : {&shown.right, &shown.left}) {
    const char* name = arm == &shown.right ? "right" : "left";
    std::printf("\n%-5s joints [deg] (URDF order 1 2 7 3 4 5 6):", name);
    for (int i = 0; i < arm->q_rad.size(); ++i) std::printf(" %8.3f", arm->q_rad[i] * kRadToDeg);
    if (arm->q_rad.size() == 0) std::printf(" (none)");
    std::printf("\n%-5s wrench: F [%.3f %.3f %.3f] N  T [%.4f %.4f %.4f] N m\n", name, arm->wrench_S.force_N.x(),
                arm->wrench_S.force_N.y(), arm->wrench_S.force_N.z(), arm->wrench_S.torque_Nm.x(),
                arm->wrench_S.torque_Nm.y(), arm->wrench_S.torque_Nm.z());
  }
  if (fault_ticks > 0) failing.push_back("backend fault (" + std::to_string(fault_ticks) + " ticks): " + first_fault);
  std::printf("\n%ld ticks\n", ticks);
  if (failing.empty()) {
    std::printf("hw-check: every stream healthy\n");
    return 0;
  }
  for (const auto& f : failing) std::printf("hw-check: FAILED %s\n", f.c_str());
  // What to look at, for streams that sent nothing.
  for (const auto& s : stats) {
    if (s.received > 0) continue;
    const bool egm = s.name.rfind("egm", 0) == 0;
    const hardware::ArmConfig& a = s.name.find("right") != std::string::npos ? hw.right : hw.left;
    if (egm) {
      std::printf("  %s: is the arm's RAPID task running EGMRunJoint, with its UCdevice sending to this PC's port %u, "
                  "from %s?%s\n",
                  s.name.c_str(), a.egm.local.port, a.egm.controller.addressString().c_str(),
                  s.foreign > 0 ? " (datagrams came from another address: see controller_address)" : "");
    } else {
      std::printf("  %s: does the Net F/T box at %s answer (ping), with RDT enabled on its web page?\n", s.name.c_str(),
                  a.ft.sensor.toString().c_str());
    }
  }
  return 1;
}

}  // namespace capstan::app
