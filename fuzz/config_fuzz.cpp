// libFuzzer targets for the text loaders: the input is a YAML document fed
// to one loader; a loader may refuse it (ConfigError, with the field named)
// but never crash, hang or throw anything else.
#include "engine/io/config_error.h"
#include "engine/config/params.h"
#include "engine/io/session_script.h"
#include "engine/hardware/hardware_config.h"
#include "sim/scenario.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#ifndef CAPSTAN_FUZZ_LOADER
#error "define CAPSTAN_FUZZ_LOADER to scenario, params, script or hwconfig"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
#if CAPSTAN_FUZZ_LOADER == 1
    (void)capstan::sim::parseScenario(text, "fuzz.yaml");
#elif CAPSTAN_FUZZ_LOADER == 2
    (void)capstan::engine::parseParams(text, "fuzz.yaml");
#elif CAPSTAN_FUZZ_LOADER == 3
    (void)capstan::engine::parseSessionScript(text, "fuzz.yaml");
#else
    (void)capstan::hardware::parseHardwareConfig(text, "fuzz.yaml");
#endif
  } catch (const capstan::engine::ConfigError&) {
    // a clear refusal: fine
  }
  return 0;
}
