#include "engine/record/run_log_schemas.h"

namespace capstan::engine::run_log_schemas {
namespace {

// JSON Schema building blocks.
std::string num(const char* d) { return std::string(R"({"type":"number","description":")") + d + "\"}"; }
std::string integer(const char* d) { return std::string(R"({"type":"integer","description":")") + d + "\"}"; }
std::string boolean(const char* d) { return std::string(R"({"type":"boolean","description":")") + d + "\"}"; }
std::string text(const char* d) { return std::string(R"({"type":"string","description":")") + d + "\"}"; }
std::string array(const char* d, int n = -1) {
  std::string s = R"({"type":"array","items":{"type":["number","null"]},"description":")" + std::string(d) + "\"";
  if (n >= 0) s += ",\"minItems\":" + std::to_string(n) + ",\"maxItems\":" + std::to_string(n);
  return s + "}";
}
std::string object(const std::string& title, const char* d, const std::vector<std::pair<std::string, std::string>>& props) {
  std::string s = R"({"title":")" + title + R"(","description":")" + d + R"(","type":"object","properties":{)";
  for (std::size_t i = 0; i < props.size(); ++i) s += (i ? "," : "") + ("\"" + props[i].first + "\":") + props[i].second;
  return s + "}}";
}
const std::string kTime = num("the engine's time since the run started [s]");

std::string wrench() {
  return object("capstan.WristWrench", "one wrist's force-torque sensor, at 10 Hz (every tick is in /ticks)",
                {{"t", kTime},
                 {"raw", object("capstan.Wrench", "the sensor's reading in its frame {S}: tool weight and bias in it [N, N m]",
                                {{"force", array("[N] in {S}", 3)}, {"torque", array("[N m] in {S}", 3)}})},
                 {"compensated", object("capstan.Wrench", "the DLO's force on the gripper and its torque about the TCP, in the base frame {B}, tool weight and bias removed",
                                        {{"force", array("[N] in {B}", 3)}, {"torque", array("[N m] in {B}, about the TCP", 3)}})},
                 {"sample_time", num("time of the sensor sample [s]")},
                 {"sequence", integer("the sensor's sample counter")}});
}
std::string joints() {
  return object("capstan.ArmJoints", "one arm's joints, at 10 Hz (URDF order, 7 joints; measured velocities and every tick are in /ticks)",
                {{"t", kTime},
                 {"position", array("joint positions [rad]")},
                 {"command", array("commanded joint velocities [rad/s] (empty when the command was a Cartesian twist)")}});
}
std::string pose(const char* what) {
  return object("capstan.Pose", what,
                {{"position", array("[m] in the base frame {B}", 3)}, {"orientation", array("unit quaternion x y z w, {B} from the frame", 4)}});
}
std::string poses() {
  return object("capstan.ArmPoses", "one arm's TCP, at 10 Hz, in the base frame {B} (z up, x forward; the sensor frame is in /tf, every tick in /ticks)",
                {{"t", kTime},
                 {"tcp", pose("the tool centre point {T}")},
                 {"twist", array("the TCP twist in {B}: v [m/s] x y z, w [rad/s] x y z", 6)}});
}
std::string command() {
  return object("capstan.Command", "what the engine wrote to the backend, at 10 Hz",
                {{"t", kTime},
                 {"mode", text("joint_velocity or twist")},
                 {"twist_right", array("right TCP twist command in {B}: v [m/s], w [rad/s]", 6)},
                 {"twist_left", array("left TCP twist command in {B}: v [m/s], w [rad/s]", 6)}});
}
std::string estimate() {
  return object("capstan.Estimate", "the contact being estimated, at 10 Hz: the Kalman filter's state and the convergence monitor's (p and the eigenvalues every tick in /ticks)",
                {{"t", kTime},
                 {"valid", boolean("a contact is being estimated")},
                 {"key", integer("the contact's record key")},
                 {"point", integer("its graph point id (-1 before convergence)")},
                 {"class", text("U, B, F")},
                 {"p", array("p_hat, the DLO's centre line at the contact, in {B} [m]", 3)},
                 {"P", array("its covariance, row-major 3x3 [m^2]", 9)},
                 {"eigenvalues", array("P's eigenvalues, ascending [m^2]", 3)},
                 {"converged", boolean("the record converged (Section IV's test)")},
                 {"held", boolean("the point holds as the DLO wraps it")},
                 {"monitor_converged", boolean("the monitor's test holds this tick")},
                 {"bound", num("T_v, the eigenvalue bound [m^2]")},
                 {"error_mm", array("p_hat minus the truth [mm] (null without a truth)", 3)}});
}
std::string pipeline() {
  return object("capstan.PipelineState", "the pipeline's and the active primitive's state, at 10 Hz",
                {{"t", kTime},
                 {"state", text("the pipeline's state in words")},
                 {"primitive", text("the active primitive (empty none)")},
                 {"primitive_state", text("its state")},
                 {"running", boolean("a pipeline runs")},
                 {"done", boolean("it ended")},
                 {"failed", boolean("it failed")},
                 {"tension_right", num("the graph's right end edge tension [N]")},
                 {"tension_left", num("the graph's left end edge tension [N]")},
                 {"engine_status", integer("0 ok, 1 e-stop, 2 fault")},
                 {"engine_status_text", text("why, when not ok")}});
}
std::string status() {
  return object("capstan.BackendStatus", "the backend's status, written when it changes",
                {{"t", kTime}, {"status", integer("0 ok, 1 starting, 2 stopped, 3 fault")}, {"text", text("why")}});
}
std::string event() {
  return object("capstan.Event", "a pipeline event",
                {{"t", num("when [s]")}, {"kind", text("started, contact_detected, converged, fixed, classified, ...")},
                 {"point", integer("the graph point it concerns (-1 none)")}, {"text", text("for a person")}});
}
std::string graph() {
  return object("capstan.Graph",
                "the semantic graph: points (index, id, class U/B/F/G, p_m the DLO's centre line and surface_m the contacted "
                "surface in {B} [m], q_wxyz, covariance_m2, converged, held, fixed) and edges (from, to, length_m, tension_N, sag_m)",
                {{"points", R"({"type":"array","items":{"type":"object"},"description":"feature points, positions in {B} [m]"})"},
                 {"edges", R"({"type":"array","items":{"type":"object"},"description":"edges between consecutive points: length [m], tension [N]"})"}});
}
std::string truth() {
  return object("capstan.Truth", "the simulator's ground truth, at 10 Hz (posts and clamps in the order of the metadata's truth; every tick in /ticks)",
                {{"t", kTime},
                 {"valid", boolean("always true here")},
                 {"contacts", R"({"type":"array","items":{"type":"object","properties":{"in_contact":{"type":"boolean"},"ticks":{"type":"integer","description":"ticks in contact so far"},"mean":{"type":"array","description":"running mean of the DLO's point at the contact in {B} [m]"},"now":{"type":"array","description":"the DLO's point at the contact this tick in {B} [m]"},"surface_now":{"type":"array","description":"the contacted surface this tick in {B} [m]"}}}})"},
                 {"tension_right", num("the cable's internal force next to the right grasp [N]")},
                 {"tension_left", num("next to the left grasp [N]")}});
}

// The Foxglove schemas, as far as their fields are used here.
const std::string kFoxTime = R"({"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}})";
const std::string kVec3 = R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}})";
const std::string kQuat = R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}})";
const std::string kColor = R"({"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}})";
const std::string kPose = R"({"type":"object","properties":{"position":)" + kVec3 + R"(,"orientation":)" + kQuat + "}}";
std::string prims(const std::string& extra) {
  return R"({"type":"array","items":{"type":"object","properties":{"pose":)" + kPose + R"(,"color":)" + kColor + extra + "}}}";
}
std::string sceneUpdate() {
  const std::string entity = R"({"title":"foxglove.SceneEntity","type":"object","properties":{"timestamp":)" + kFoxTime +
                             R"(,"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":)" + kFoxTime +
                             R"(,"frame_locked":{"type":"boolean"},"metadata":{"type":"array"},"arrows":{"type":"array"},"cubes":)" +
                             prims(R"(,"size":)" + kVec3) + R"(,"spheres":)" + prims(R"(,"size":)" + kVec3) + R"(,"cylinders":)" +
                             prims(R"(,"size":)" + kVec3 + R"(,"bottom_scale":{"type":"number"},"top_scale":{"type":"number"})") +
                             R"(,"lines":)" +
                             prims(R"(,"type":{"type":"integer"},"thickness":{"type":"number"},"scale_invariant":{"type":"boolean"},"points":{"type":"array","items":)" +
                                   kVec3 + R"(},"colors":{"type":"array"},"indices":{"type":"array"})") +
                             R"(,"triangles":{"type":"array"},"texts":)" +
                             prims(R"(,"billboard":{"type":"boolean"},"font_size":{"type":"number"},"scale_invariant":{"type":"boolean"},"text":{"type":"string"})") +
                             R"(,"models":{"type":"array"}}})";
  return R"({"title":"foxglove.SceneUpdate","description":"An update to the entities displayed in a 3D scene: the cell (table, posts, fixtures), the cable, the semantic graph's points (by class, labelled, 3-sigma covariance ellipsoids) and its edges coloured by tension (blue slack to red at the tension limit); frame base","type":"object","properties":{"deletions":{"type":"array"},"entities":{"type":"array","items":)" +
         entity + "}}}";
}
std::string frameTransforms() {
  return R"({"title":"foxglove.FrameTransforms","description":"the robot's frames in the base frame: tcp_right, tcp_left, sensor_right, sensor_left [m]","type":"object","properties":{"transforms":{"type":"array","items":{"title":"foxglove.FrameTransform","type":"object","properties":{"timestamp":)" +
         kFoxTime + R"(,"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":)" + kVec3 +
         R"(,"rotation":)" + kQuat + "}}}}}";
}
std::string log() {
  return R"({"title":"foxglove.Log","description":"the pipeline's events as log lines","type":"object","properties":{"timestamp":)" + kFoxTime +
         R"(,"level":{"type":"integer","description":"2 info, 4 error"},"message":{"type":"string"},"name":{"type":"string"},"file":{"type":"string"},"line":{"type":"integer","minimum":0}}})";
}

}  // namespace

const std::vector<Channel>& channels() {
  static const std::vector<Channel> c = {
      {"/wrist/right/wrench", "capstan.WristWrench", wrench(), false},
      {"/wrist/left/wrench", "capstan.WristWrench", wrench(), false},
      {"/arm/right/joints", "capstan.ArmJoints", joints(), false},
      {"/arm/left/joints", "capstan.ArmJoints", joints(), false},
      {"/arm/right/poses", "capstan.ArmPoses", poses(), false},
      {"/arm/left/poses", "capstan.ArmPoses", poses(), false},
      {"/command", "capstan.Command", command(), false},
      {"/estimate", "capstan.Estimate", estimate(), false},
      {"/pipeline", "capstan.PipelineState", pipeline(), false},
      {"/backend/status", "capstan.BackendStatus", status(), false},
      {"/events", "capstan.Event", event(), false},
      {"/log", "foxglove.Log", log(), false},
      {"/graph", "capstan.Graph", graph(), false},
      {"/scene", "foxglove.SceneUpdate", sceneUpdate(), false},
      {"/tf", "foxglove.FrameTransforms", frameTransforms(), false},
      {"/truth", "capstan.Truth", truth(), true},
  };
  return c;
}

}  // namespace capstan::engine::run_log_schemas
