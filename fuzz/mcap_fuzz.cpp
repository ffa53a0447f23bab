// libFuzzer target: the MCAP reader (engine/io/mcap.h), the JSON of the
// run log's messages and its /ticks blocks (engine/io/tick_block.h), each
// message and the input itself. Anything but ConfigError (a damaged file)
// or std::invalid_argument (a bad message) escaping is a crash.
//
// CAPSTAN_MCAP_SEED=FILE writes a small valid log there and exits: the
// seed corpus (scripts/fuzz), made fresh from the writer each run.
#include "engine/io/config_error.h"
#include "engine/io/json_value.h"
#include "engine/io/mcap.h"
#include "engine/io/tick_block.h"
#include "engine/record/mcap_writer.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* seed = std::getenv("CAPSTAN_MCAP_SEED")) {
    using namespace capstan::engine::mcap;
    namespace tick_block = capstan::engine::tick_block;
    Writer w;
    Writer::Options opt;
    opt.chunk_bytes = 256;
    std::string error;
    if (!w.open(seed, opt, error)) std::exit(1);
    const auto s = w.addSchema("capstan.WristWrench", "jsonschema", R"({"type":"object"})");
    const auto c = w.addChannel(s, "/wrist/right/wrench", "json", {{"frame", "S"}});
    const auto ts = w.addSchema(tick_block::kSchemaName, "protobuf", "");  // the seed under -max_len
    const auto tc = w.addChannel(ts, "/ticks", "protobuf", {}, true);
    w.addMetadata("capstan", {{"format", "capstan-run-log 3"}});
    for (int k = 0; k < 8; ++k) {
      w.write(c, 4000000ULL * k, R"({"t":)" + std::to_string(0.004 * k) + R"(,"raw":{"force":[0.1,-2,3e-3],"torque":[0,0,null]}})");
    }
    for (int b = 0; b < 3; ++b) {
      tick_block::Block block = tick_block::emptyBlock(1);
      block.first_tick = 4u * b;
      block.ticks = 4;
      const std::pair<tick_block::Group*, const std::vector<tick_block::Series>*> groups[] = {
          {&block.top, &tick_block::topSeries()},       {&block.right, &tick_block::armSeries()},
          {&block.left, &tick_block::armSeries()},      {&block.engine, &tick_block::engineSeries()},
          {&block.truth[0], &tick_block::truthSeries()}};
      for (const auto& [g, spec] : groups) {
        for (std::size_t k = 0; k < spec->size(); ++k) {
          const int width = (*spec)[k].width > 0 ? (*spec)[k].width : 7;
          for (int t = 0; t < 4 * width; ++t) g->values[k].push_back(0.001 * (t + b) * (t % 3 - 1));
        }
      }
      block.pipeline_state.push_back({0, "search"});
      block.primitive.push_back({2, "A"});
      w.write(tc, 16000000ULL * b, tick_block::encode(block));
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
      try {
        (void)capstan::engine::tick_block::decode(m.data);
      } catch (const std::invalid_argument&) {
      }
    }
  } catch (const capstan::engine::ConfigError&) {
  }
  try {
    (void)capstan::engine::JsonValue::parse(bytes);
  } catch (const std::invalid_argument&) {
  }
  try {
    (void)capstan::engine::tick_block::decode(bytes);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
