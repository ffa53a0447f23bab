// libFuzzer target: the MCAP reader (engine/io/mcap.h) and the JSON of the
// run log's messages. Anything but ConfigError (a damaged file) or
// std::invalid_argument (a bad message) escaping is a crash.
//
// CAPSTAN_MCAP_SEED=FILE writes a small valid log there and exits: the
// seed corpus (scripts/fuzz), made fresh from the writer each run.
#include "engine/io/config_error.h"
#include "engine/io/json_value.h"
#include "engine/io/mcap.h"
#include "engine/record/mcap_writer.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* seed = std::getenv("CAPSTAN_MCAP_SEED")) {
    using namespace capstan::engine::mcap;
    Writer w;
    Writer::Options opt;
    opt.chunk_bytes = 256;
    std::string error;
    if (!w.open(seed, opt, error)) std::exit(1);
    const auto s = w.addSchema("capstan.WristWrench", "jsonschema", R"({"type":"object"})");
    const auto c = w.addChannel(s, "/wrist/right/wrench", "json", {{"frame", "S"}});
    w.addMetadata("capstan", {{"format", "capstan-run-log 2"}});
    for (int k = 0; k < 12; ++k) {
      w.write(c, 4000000ULL * k, R"({"t":)" + std::to_string(0.004 * k) + R"(,"raw":{"force":[0.1,-2,3e-3],"torque":[0,0,null]}})");
    }
    w.close();
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const capstan::engine::mcap::File f = capstan::engine::mcap::readBytes(bytes, "fuzz.mcap");
    for (const auto& m : f.messages) {
      try {
        const capstan::engine::JsonValue v = capstan::engine::JsonValue::parse(m.data);
        if (const auto* t = v.get("t")) (void)t->number();
      } catch (const std::invalid_argument&) {
      }
    }
  } catch (const capstan::engine::ConfigError&) {
  }
  try {
    (void)capstan::engine::JsonValue::parse(bytes);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
