#include "engine/io/session_script.h"

#include "engine/io/config_error.h"
#include "engine/io/yaml_reader.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace capstan::engine {
namespace {

const std::set<std::string> kEvents = {"contact_detected", "converged", "new_contact", "fixed", "classified",
                                       "fixture_detected", "held", "tared", "done", "failed"};
const std::map<char, std::set<std::string>> kPrimitiveFields = {
    {'A', {"direction", "distance_m", "speed_m_s", "back_and_forth", "tension_N"}},
    {'B', {"arm", "direction", "distance_m", "speed_m_s", "back_and_forth", "tension_N"}},
    {'C', {"arm", "angle_deg", "speed_deg_s", "tension_N"}},
    {'D', {"arm", "angle_deg", "speed_deg_s", "tension_N"}},
    {'E', {"arm"}},
};

std::string at(int line) { return " (line " + std::to_string(line) + ")"; }

}  // namespace

SessionScript parseSessionScript(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name, "", "not valid YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsSequence() || root.size() == 0) throw ConfigError(name, "", "a script is a non-empty list of steps");
  SessionScript script;
  script.file = name;
  for (size_t i = 0; i < root.size(); ++i) {
    const YAML::Node n = root[i];
    const int line = n.Mark().line + 1;
    const std::string field = "step " + std::to_string(i + 1);
    if (!n.IsMap() || n.size() != 1) throw ConfigError(name, field, "each step is a map with one key" + at(line));
    const std::string key = n.begin()->first.Scalar();
    const YAML::Node v = n.begin()->second;
    ScriptStep s;
    s.line = line;
    auto scalar = [&]() -> std::string {
      if (!v.IsScalar()) throw ConfigError(name, field + "." + key, "expected a single value" + at(line));
      return v.Scalar();
    };
    auto number = [&](const YAML::Node& x, const std::string& f) {
      double d = 0.0;
      if (!x.IsScalar() || !YAML::convert<double>::decode(x, d) || !std::isfinite(d)) {
        throw ConfigError(name, field + "." + f, "expected a number, got '" + (x.IsScalar() ? x.Scalar() : "a list/map") + "'" + at(line));
      }
      return d;
    };
    if (key == "load_scenario") {
      s.kind = ScriptStep::Kind::kLoadScenario;
      s.text = scalar();
    } else if (key == "knowledge") {
      s.kind = ScriptStep::Kind::kKnowledge;
      s.text = scalar();
      if (s.text != "operator" && s.text != "perfect") {
        throw ConfigError(name, field + ".knowledge", "value '" + s.text + "' is not operator or perfect" + at(line));
      }
    } else if (key == "run_pipeline") {
      s.kind = ScriptStep::Kind::kRunPipeline;
      s.text = "two-sensor";
      if (v.IsMap()) {
        YamlMap m(v, name, field + ".run_pipeline");
        if (m.has("estimator")) s.text = m.choice("estimator", {"two-sensor", "one-sensor"});
        m.done();
      }
    } else if (key == "primitive") {
      s.kind = ScriptStep::Kind::kPrimitive;
      if (!v.IsMap() || !v["type"]) throw ConfigError(name, field + ".primitive.type", "missing (A, B, C, D or E)" + at(line));
      s.primitive = v["type"].Scalar();
      if (s.primitive.size() != 1 || !kPrimitiveFields.count(s.primitive[0])) {
        throw ConfigError(name, field + ".primitive.type", "value '" + s.primitive + "' is not A, B, C, D or E" + at(line));
      }
      for (const auto& kv : v) {
        const std::string k = kv.first.Scalar();
        if (k == "type") continue;
        if (!kPrimitiveFields.at(s.primitive[0]).count(k)) {
          throw ConfigError(name, field + ".primitive." + k, "unknown for primitive " + s.primitive + at(line));
        }
        if (k == "arm") {
          const std::string a = kv.second.Scalar();
          if (a != "left" && a != "right") throw ConfigError(name, field + ".primitive.arm", "value '" + a + "' is not left or right" + at(line));
          s.values["arm_left"] = a == "left" ? 1.0 : 0.0;
        } else if (k == "direction") {
          if (!kv.second.IsSequence() || kv.second.size() != 3) {
            throw ConfigError(name, field + ".primitive.direction", "expected [x, y, z]" + at(line));
          }
          for (int c = 0; c < 3; ++c) s.values["direction" + std::to_string(c)] = number(kv.second[c], "primitive.direction");
        } else {
          s.values[k] = number(kv.second, "primitive." + k);
        }
      }
    } else if (key == "wait") {
      if (!v.IsMap()) throw ConfigError(name, field + ".wait", "expected {event: NAME, timeout_s: T} or {time_s: T}" + at(line));
      YamlMap m(v, name, field + ".wait");
      if (m.has("event")) {
        s.kind = ScriptStep::Kind::kWaitEvent;
        s.text = m.text("event");
        if (!kEvents.count(s.text)) throw ConfigError(name, field + ".wait.event", "value '" + s.text + "' is not an event" + at(line));
        s.number = m.positive("timeout_s");
      } else {
        s.kind = ScriptStep::Kind::kWaitTime;
        s.number = m.positive("time_s");
      }
      m.done();
    } else if (key == "camera") {
      s.kind = ScriptStep::Kind::kCamera;
      s.text = scalar();
      if (s.text != "front" && s.text != "top" && s.text != "side") {
        throw ConfigError(name, field + ".camera", "value '" + s.text + "' is not front, top or side" + at(line));
      }
    } else if (key == "screenshot") {
      s.kind = ScriptStep::Kind::kScreenshot;
      s.text = scalar();
    } else if (key == "assert_classes") {
      s.kind = ScriptStep::Kind::kAssertClass;
      if (!v.IsMap()) throw ConfigError(name, field + ".assert_classes", "expected {U: n, B: n, F: n}" + at(line));
      for (const auto& kv : v) {
        const std::string k = kv.first.Scalar();
        if (k != "U" && k != "B" && k != "F") throw ConfigError(name, field + ".assert_classes." + k, "not U, B or F" + at(line));
        s.values[k] = number(kv.second, "assert_classes." + k);
      }
    } else if (key == "assert_points") {
      s.kind = ScriptStep::Kind::kAssertPoints;
      s.number = number(v, "assert_points");
    } else {
      throw ConfigError(name, field, "unknown step '" + key + "'" + at(line));
    }
    script.steps.push_back(s);
  }
  return script;
}

SessionScript loadSessionScript(const std::string& file) { return parseSessionScript(readConfigText(file), file); }

}  // namespace capstan::engine
