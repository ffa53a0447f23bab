#include "app/hw_calibrate.h"

#include "engine/control/robot_model.h"
#include "engine/hardware/hardware_backend.h"
#include "engine/hardware/tool_calibration.h"

#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>

namespace capstan::app {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// One second of one arm's readings.
struct Window {
  std::deque<Eigen::VectorXd> q;
  std::deque<Eigen::Matrix<double, 6, 1>> w;
  void add(const engine::ArmMeasurement& a, std::size_t n) {
    q.push_back(a.q_rad);
    Eigen::Matrix<double, 6, 1> v;
    v << a.wrench_S.force_N, a.wrench_S.torque_Nm;
    w.push_back(v);
    while (q.size() > n) {
      q.pop_front();
      w.pop_front();
    }
  }
  bool still(std::size_t n, double tol_rad) const {
    if (q.size() < n) return false;
    for (const auto& x : q) {
      if ((x - q.back()).cwiseAbs().maxCoeff() > tol_rad) return false;
    }
    return true;
  }
  // The mean of samples [from, to).
  Eigen::Matrix<double, 6, 1> meanOf(std::size_t from, std::size_t to) const {
    Eigen::Matrix<double, 6, 1> m = Eigen::Matrix<double, 6, 1>::Zero();
    for (std::size_t i = from; i < to; ++i) m += w[i];
    return m / static_cast<double>(to - from);
  }
  // The wrench has settled when the means of the window's last two
  // quarters agree: a sensor packet that arrives late (the wrench still of
  // the last pose while the joints are already still at this one) or the
  // tool ringing after the motion moves the third quarter's mean. The
  // bounds are about ten times the quarter means' noise on a Net F/T
  // (0.05 N, 0.002 N m per sample at 250 Hz).
  bool settled() const {
    const std::size_t n = w.size();
    const Eigen::Matrix<double, 6, 1> d = meanOf(n / 2, 3 * n / 4) - meanOf(3 * n / 4, n);
    return d.head<3>().norm() < 0.03 && d.tail<3>().norm() < 0.0015;
  }
  // The pose's wrench: the mean of the window's last half, after the
  // settling the joints' stillness does not see.
  engine::Wrench mean() const {
    const Eigen::Matrix<double, 6, 1> m = meanOf(w.size() / 2, w.size());
    engine::Wrench r;
    r.force_N = m.head<3>();
    r.torque_Nm = m.tail<3>();
    return r;
  }
};

bool isNew(const Eigen::Matrix3d& R, const std::vector<hardware::StaticPose>& have, double min_rad) {
  for (const auto& p : have) {
    if (Eigen::AngleAxisd(p.R_BT.transpose() * R).angle() < min_rad) return false;
  }
  return true;
}

}  // namespace

int hwCalibrate(const std::string& file, int poses, double timeout_s, const std::string& out_file) {
  hardware::HardwareConfig hw = hardware::loadHardwareConfig(file);
  const auto robot = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  hardware::HardwareBackend backend(hw, robot);
  std::string error;
  if (!backend.connect(error)) {
    std::fprintf(stderr, "hw-calibrate: %s\n", error.c_str());
    return 2;
  }
  std::printf("hw-calibrate: waiting for %d still poses (1 s each, 15 deg apart) within %.0f s; nothing moves here:\n"
              "  run the wrists through the poses from the robot's program, grippers empty\n",
              poses, timeout_s);
  const std::size_t n = static_cast<std::size_t>(hw.control_rate_hz);  // one second
  Window wr, wl;
  std::vector<hardware::StaticPose> right, left;
  int taken = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (taken < poses && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    const engine::Measurement m = backend.read();
    backend.write(engine::Command::zero());
    if (m.status != engine::BackendStatus::kOk) {
      wr = {};
      wl = {};
      if (m.status == engine::BackendStatus::kFault) {
        std::fprintf(stderr, "hw-calibrate: backend fault: %s\n", m.status_text.c_str());
        backend.stop();
        return 1;
      }
      continue;
    }
    wr.add(m.right, n);
    wl.add(m.left, n);
    constexpr double kStill = 1e-3;  // rad over the second
    if (!wr.still(n, kStill) || !wl.still(n, kStill) || !wr.settled() || !wl.settled()) continue;
    const Eigen::Matrix3d Rr = m.right.X_BT.rotation(), Rl = m.left.X_BT.rotation();
    constexpr double kApart = 15.0 / kRadToDeg;
    const bool new_r = isNew(Rr, right, kApart), new_l = isNew(Rl, left, kApart);
    if (!new_r && !new_l) continue;
    right.push_back({Rr, wr.mean()});
    left.push_back({Rl, wl.mean()});
    ++taken;
    std::printf("pose %d: right |F| %.3f N, left |F| %.3f N\n", taken, right.back().wrench_S.force_N.norm(),
                left.back().wrench_S.force_N.norm());
    std::fflush(stdout);
    wr = {};
    wl = {};
  }
  backend.stop();
  if (taken < 3) {
    std::printf("hw-calibrate: FAILED: %d still poses within %.0f s, at least 3 are needed\n", taken, timeout_s);
    return 1;
  }
  int rc = 0;
  for (auto [name, samples, wrist] :
       {std::tuple{"right", &right, &hw.right.calibration}, std::tuple{"left", &left, &hw.left.calibration}}) {
    const hardware::ToolCalibrationResult r = hardware::estimateToolCalibration(*samples, wrist->X_TS.linear());
    if (!r.ok) {
      std::printf("hw-calibrate: FAILED %s wrist: %s\n", name, r.error.c_str());
      rc = 1;
      continue;
    }
    const double turn = Eigen::AngleAxisd(wrist->X_TS.linear().transpose() * r.R_TS).angle() * kRadToDeg;
    wrist->tool = r.tool;
    wrist->X_TS.linear() = r.R_TS;
    std::printf("%-5s mass %.4f kg, com [%.4f %.4f %.4f] m, force bias [%.3f %.3f %.3f] N, torque bias [%.4f %.4f %.4f] N m,\n"
                "      sensor turned %.2f deg from the file's; residual %.4f N, %.5f N m\n",
                name, r.tool.mass_kg, r.tool.com_S_m.x(), r.tool.com_S_m.y(), r.tool.com_S_m.z(), r.tool.force_bias_N.x(),
                r.tool.force_bias_N.y(), r.tool.force_bias_N.z(), r.tool.torque_bias_Nm.x(), r.tool.torque_bias_Nm.y(),
                r.tool.torque_bias_Nm.z(), turn, r.force_rms_N, r.torque_rms_Nm);
  }
  if (rc != 0) return rc;
  const auto parent = std::filesystem::path(out_file).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  std::ofstream(out_file) << hardware::calibrationYaml(hw.right.calibration, hw.left.calibration);
  std::printf("hw-calibrate: written %s (name it as `calibration:` in the cell file to use it)\n", out_file.c_str());
  return 0;
}

}  // namespace capstan::app
