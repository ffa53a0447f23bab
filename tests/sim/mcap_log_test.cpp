// The MCAP run log of a whole pipeline run on configuration 1: every
// channel with its schema, read back by our reader and by the official
// TypeScript one (@mcap/core, installed by scripts/setup into build/npm),
// smaller than the CSV export-csv makes of it; a log cut at half its
// length replays up to its last whole chunk.
#include "engine/backend/replay_backend.h"
#include "engine/config/params.h"
#include "engine/io/config_error.h"
#include "engine/io/json_value.h"
#include "engine/io/mcap.h"
#include "engine/io/run_log.h"
#include "engine/io/tick_block.h"
#include "engine/record/run_log_schemas.h"
#include "engine/record/run_log_writer.h"
#include "sim/engine_setup.h"
#include "sim/pipeline_run.h"
#include "sim/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

namespace capstan::sim {
namespace {

struct Recorded {
  runner::RunResult run;
  std::string mcap;
};

// One whole run, recorded once for the tests below.
const Recorded& recorded() {
  static const Recorded r = [] {
    // Each test is its own process under ctest -j: a folder of its own.
    const auto dir = std::filesystem::temp_directory_path() /
                     ("capstan_mcap_log_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir);
    const Scenario sc = loadScenario(scenarioPath("config1"));
    Recorded out;
    out.run = runPipeline(sc, engine::loadParams(engine::defaultParamsPath()), 1, engine::EstimatorKind::kTwoSensor,
                          dir.string());
    out.mcap = out.run.log_base + ".mcap";
    return out;
  }();
  return r;
}

std::string run(const std::string& command) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(command.c_str(), "r"), pclose);
  if (!p) return out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p.get())) out += buf;
  return out;
}

TEST(McapLog, APipelineRunWritesEveryChannelWithItsSchema) {
  const Recorded& r = recorded();
  ASSERT_TRUE(std::filesystem::exists(r.mcap)) << r.mcap;
  const engine::mcap::File f = engine::mcap::readFile(r.mcap);
  EXPECT_TRUE(f.complete) << f.recovery;
  const auto ids = engine::mcap::channelIds(f);
  std::map<std::string, int> counts;
  for (const auto& m : f.messages) ++counts[f.channels.at(m.channel_id).topic];
  for (const auto& c : engine::run_log_schemas::channels()) {
    ASSERT_TRUE(ids.count(c.topic)) << c.topic;
    const auto& ch = f.channels.at(ids.at(c.topic));
    EXPECT_EQ(ch.message_encoding, "json");
    const auto& schema = f.schemas.at(ch.schema_id);
    EXPECT_EQ(schema.name, c.schema_name);
    EXPECT_EQ(schema.encoding, "jsonschema");
    EXPECT_NO_THROW(engine::JsonValue::parse(schema.data)) << c.topic;
    EXPECT_GT(counts[c.topic], 0) << c.topic << " has no message";
  }
  // Every tick is in /ticks: protobuf blocks of 50 ticks (0.2 s), one after
  // the other, that decode on their own.
  ASSERT_TRUE(ids.count("/ticks"));
  const auto& ticks_ch = f.channels.at(ids.at("/ticks"));
  EXPECT_EQ(ticks_ch.message_encoding, "protobuf");
  EXPECT_EQ(f.schemas.at(ticks_ch.schema_id).encoding, "protobuf");
  EXPECT_EQ(f.schemas.at(ticks_ch.schema_id).name, "capstan.TickBlock");
  EXPECT_EQ(f.schemas.at(ticks_ch.schema_id).data, engine::tick_block::descriptorSet());
  EXPECT_NO_THROW(engine::JsonValue::parse(ticks_ch.metadata.at("layout")));
  std::uint64_t ticks = 0;
  for (const auto& m : f.messages) {
    if (m.channel_id != ticks_ch.id) continue;
    const engine::tick_block::Block b = engine::tick_block::decode(m.data);
    EXPECT_EQ(b.first_tick, ticks);
    EXPECT_LE(b.ticks, 50u);
    ticks += b.ticks;
  }
  EXPECT_GT(ticks, 25000u);  // configuration 1: 107 s at 250 Hz
  EXPECT_EQ(counts["/ticks"], static_cast<int>((ticks + 49) / 50));
  // The channels a tool plots, at 10 Hz (every 25th tick).
  for (const char* display : {"/wrist/right/wrench", "/wrist/left/wrench", "/arm/right/joints", "/arm/left/poses", "/estimate",
                              "/pipeline", "/truth", "/command", "/tf"}) {
    EXPECT_EQ(counts[display], static_cast<int>((ticks + 24) / 25)) << display;
  }
  EXPECT_EQ(counts["/events"], static_cast<int>(r.run.events.size()));
  EXPECT_EQ(counts["/log"], counts["/events"]);
  EXPECT_NEAR(counts["/scene"], ticks / 25, counts["/events"]);
  EXPECT_NEAR(counts["/graph"], ticks / 125, counts["/events"] + 1);
  // The metadata: what replay needs and what a person asks of a log.
  ASSERT_FALSE(f.metadata.empty());
  const auto& md = f.metadata.front().values;
  EXPECT_EQ(md.at("scenario"), "config1");
  EXPECT_EQ(md.at("seed"), "1");
  EXPECT_EQ(md.at("estimator"), "two-sensor");
  EXPECT_FALSE(md.at("version").empty());
  EXPECT_NE(md.at("params").find("sigma_N2mm"), std::string::npos);
}

TEST(McapLog, TheRowsReadBackAreTheTicksAndExportCsvKeepsTheColumns) {
  const Recorded& r = recorded();
  const engine::McapRunLog log = engine::readMcapRunLog(r.mcap);
  EXPECT_TRUE(log.complete);
  ASSERT_GT(log.rows.size(), 1000u);
  EXPECT_EQ(log.meta.truth.size(), 2u);
  EXPECT_EQ(log.meta.obstacles.size(), 2u);
  std::string events;
  for (const auto& row : log.rows) {
    ASSERT_EQ(row.measurement.right.q_rad.size(), 7);
    ASSERT_TRUE(row.measurement.truth.valid);
    if (!row.events.empty()) events += (events.empty() ? "" : "; ") + row.events;
  }
  std::string expected;
  for (const auto& e : r.run.events) expected += (expected.empty() ? "" : "; ") + std::string(engine::toString(e.kind));
  EXPECT_EQ(events, expected);
  // export-csv: today's columns, one row per tick, and the CSV reads back.
  const std::string base = r.run.log_base + "_export";
  std::string error;
  ASSERT_TRUE(engine::exportRunLogCsv(r.mcap, base, error)) << error;
  const engine::RecordedRun csv = engine::loadRunLog(base + ".csv");
  ASSERT_EQ(csv.ticks.size(), log.rows.size());
  for (std::size_t i = 0; i < csv.ticks.size(); i += 97) {
    EXPECT_NEAR(csv.ticks[i].t_s, log.rows[i].measurement.t_s, 1e-9);
    EXPECT_LT((csv.ticks[i].right.wrench_S.force_N - log.rows[i].measurement.right.wrench_S.force_N).norm(), 1e-9);
    EXPECT_LT((csv.ticks[i].left.X_BT.translation() - log.rows[i].measurement.left.X_BT.translation()).norm(), 1e-9);
  }
  std::ifstream in(base + ".csv");
  std::string header;
  std::getline(in, header);
  for (const char* column : {"t_s", "wrench_R_fx_N", "tcp_L_qz", "p_hat_x_m", "lambda3_m2", "err_z_mm", "events", "q_L_6_rad",
                             "truth1_now_z_m"}) {
    EXPECT_NE(header.find(column), std::string::npos) << column;
  }
  // The bar: at most a tenth of the CSV it exports.
  const auto mcap_bytes = std::filesystem::file_size(r.mcap), csv_bytes = std::filesystem::file_size(base + ".csv");
  std::printf("MCAP %ju bytes, CSV %ju bytes: %.2f x smaller\n", static_cast<std::uintmax_t>(mcap_bytes),
              static_cast<std::uintmax_t>(csv_bytes), static_cast<double>(csv_bytes) / mcap_bytes);
  EXPECT_LE(10 * mcap_bytes, csv_bytes);
}

// The official TypeScript reader finds every channel, its schema, the same
// message counts, time range and values.
TEST(McapLog, TheOfficialTypeScriptReaderReadsIt) {
  const Recorded& r = recorded();
  const std::string npm = CAPSTAN_NPM_DIR;
  ASSERT_TRUE(std::filesystem::exists(npm + "/node_modules/@mcap/core/package.json"))
      << "@mcap/core is not installed in " << npm << " (scripts/setup installs it)";
  const std::string out = run("node " CAPSTAN_SOURCE_DIR "/tests/npm/check_mcap.cjs " + npm + " " + r.mcap + " 2>&1");
  engine::JsonValue v;
  ASSERT_NO_THROW(v = engine::JsonValue::parse(out)) << out;
  const engine::mcap::File f = engine::mcap::readFile(r.mcap);
  std::map<std::string, int> counts;
  std::map<std::string, const engine::mcap::Message*> first;
  for (const auto& m : f.messages) {
    const std::string& t = f.channels.at(m.channel_id).topic;
    if (!counts[t]++) first[t] = &m;
  }
  for (const auto& [topic, n] : counts) {
    const engine::JsonValue* ch = v.get("channels")->get(topic);
    ASSERT_NE(ch, nullptr) << topic;
    const std::string encoding = topic == "/ticks" ? "protobuf" : "json";
    EXPECT_EQ(ch->get("schema_encoding")->string(), topic == "/ticks" ? "protobuf" : "jsonschema") << topic;
    EXPECT_TRUE(ch->get("schema_parses")->boolean()) << topic;
    EXPECT_EQ(ch->get("message_encoding")->string(), encoding) << topic;
    EXPECT_EQ(static_cast<int>(v.get("counts")->get(topic)->number()), n) << topic;
  }
  // /ticks' chunks overlap the others' in time: the range is over all messages.
  std::uint64_t start = f.messages.front().log_time_ns, end = start;
  for (const auto& m : f.messages) {
    start = std::min(start, m.log_time_ns);
    end = std::max(end, m.log_time_ns);
  }
  EXPECT_EQ(std::stoull(v.get("start_ns")->string()), start);
  EXPECT_EQ(std::stoull(v.get("end_ns")->string()), end);
  EXPECT_EQ(std::stoull(v.get("statistics")->get("message_count")->string()), f.messages.size());
  EXPECT_EQ(static_cast<int>(v.get("chunks")->number()), f.chunks);
  EXPECT_TRUE(v.get("stream_done")->boolean());
  const engine::JsonValue ours = engine::JsonValue::parse(first["/wrist/right/wrench"]->data);
  const engine::JsonValue& theirs = *v.get("first")->get("/wrist/right/wrench");
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(theirs.get("raw")->get("force")->items()[k].number(), ours.get("raw")->get("force")->items()[k].number());
  }
  // protobufjs decodes /ticks from the schema's descriptors, and the layout
  // metadata rebuilds the same forces, tick by tick, as our reader does.
  const engine::McapRunLog log = engine::readMcapRunLog(r.mcap);

  ASSERT_NE(v.get("ticks"), nullptr) << out;
  ASSERT_NE(v.get("first")->get("/ticks"), nullptr) << out;
  EXPECT_EQ(static_cast<std::size_t>(v.get("ticks")->number()), log.rows.size());
  const engine::JsonValue& block = *v.get("first")->get("/ticks");
  ASSERT_NE(block.get("first_tick"), nullptr) << out;
  EXPECT_EQ(block.get("first_tick")->number(), 0);
  const auto& forces = block.get("right_force")->items();
  ASSERT_EQ(forces.size(), static_cast<std::size_t>(block.get("ticks")->number()));
  for (std::size_t t = 0; t < forces.size(); ++t) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(forces[t].items()[k].number(), log.rows[t].measurement.right.wrench_S.force_N[k]) << t;
  }
  EXPECT_EQ(v.get("metadata")->items().front().string(), "capstan");
}

// A run killed mid-way: the file cut at half its length replays up to its
// last whole chunk, and the reader says how much that is.
TEST(McapLog, ALogCutAtHalfReplaysUpToItsLastWholeChunk) {
  const Recorded& r = recorded();
  std::ifstream in(r.mcap, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  const std::string bytes = s.str();
  const std::string cut = r.run.log_base + "_cut.mcap";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  engine::RecordedRun rec = engine::loadRunLog(cut);
  EXPECT_FALSE(rec.complete);
  EXPECT_NE(rec.recovery.find("recovered"), std::string::npos) << rec.recovery;
  const engine::McapRunLog whole = engine::readMcapRunLog(r.mcap);
  EXPECT_GT(rec.ticks.size(), whole.rows.size() / 4);
  EXPECT_LT(rec.ticks.size(), whole.rows.size());
  for (std::size_t i = 0; i < rec.ticks.size(); i += 101) {
    EXPECT_EQ(rec.ticks[i].right.wrench_S.force_N, whole.rows[i].measurement.right.wrench_S.force_N);
  }
  // And it replays: the engine runs to the end of what is there.
  const Scenario sc = loadScenario(rec.meta.scenario_file);
  const engine::Params params = engine::loadParams(engine::defaultParamsPath());
  runner::RunSetup setup;
  setup.meta = rec.meta;
  setup.meta.backend = "replay";
  setup.params = params;
  setup.max_s = 1e9;
  const engine::EngineConfig config = recordedEngineConfig(rec.meta, cut, sc, params);
  const std::size_t n = rec.ticks.size();
  engine::ReplayBackend backend(std::move(rec));
  const runner::RunResult again = runner::runPipelineOn(backend, config, setup);
  EXPECT_GT(again.sim_s, 0.9 * (n - 1) / 250.0) << again.failure;
  // The events before the cut are the original's.
  ASSERT_LE(again.events.size(), r.run.events.size());
  for (std::size_t i = 0; i < again.events.size(); ++i) EXPECT_EQ(again.events[i].kind, r.run.events[i].kind);
}

TEST(McapLog, ADamagedLogIsOneErrorNamingTheFileAndTheByte) {
  const Recorded& r = recorded();
  std::ifstream in(r.mcap, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  std::string bytes = s.str();
  // The middle of the second chunk: walk the records (opcode, u64 length).
  std::size_t at = 8, chunks = 0, flip = 0;
  while (at + 9 <= bytes.size() && flip == 0) {
    std::uint64_t len = 0;
    for (int i = 7; i >= 0; --i) len = (len << 8) | static_cast<unsigned char>(bytes[at + 1 + i]);
    if (bytes[at] == 0x06 && ++chunks == 2) flip = at + 9 + len / 2;
    at += 9 + len;
  }
  ASSERT_GT(flip, 0u) << "no second chunk";
  bytes[flip] = static_cast<char>(bytes[flip] ^ 0x20);
  const std::string bad = r.run.log_base + "_flipped.mcap";
  std::ofstream(bad, std::ios::binary) << bytes;
  try {
    engine::loadRunLog(bad);
    FAIL() << "a flipped byte inside a chunk went unnoticed";
  } catch (const engine::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("_flipped.mcap"), std::string::npos) << what;
    EXPECT_NE(what.find("byte "), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace capstan::sim
