// The MCAP container: what the writer writes the reader reads back, in
// chunks, compressed or not; a file cut anywhere gives back the messages of
// its whole chunks; a flipped byte is an error naming its offset or leaves
// the messages as they were, never a crash. And the JSON the logs carry.
#include "engine/io/config_error.h"
#include "engine/io/json_value.h"
#include "engine/io/mcap.h"
#include "engine/io/run_log.h"
#include "engine/record/mcap_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace capstan::engine {
namespace {

std::string tempFile(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("capstan_mcap_" + name)).string();
}

std::string bytesOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A file of n messages on two channels, chunks of about chunk_bytes.
std::string writeSample(const std::string& path, int n, std::size_t chunk_bytes, bool compress, bool background = true) {
  mcap::Writer w;
  mcap::Writer::Options opt;
  opt.chunk_bytes = chunk_bytes;
  opt.compress = compress;
  opt.background = background;
  std::string error;
  EXPECT_TRUE(w.open(path, opt, error)) << error;
  const auto s1 = w.addSchema("test.A", "jsonschema", R"({"type":"object"})");
  const auto c1 = w.addChannel(s1, "/a", "json", {{"unit", "m"}});
  const auto c2 = w.addChannel(s1, "/b", "json");
  w.addMetadata("capstan", {{"format", "test"}, {"seed", "7"}});
  for (int k = 0; k < n; ++k) {
    w.write(c1, 1000000ULL * k, "{\"k\":" + std::to_string(k) + "}");
    if (k % 3 == 0) w.write(c2, 1000000ULL * k, "{\"b\":" + std::to_string(k) + "}");
  }
  w.close();
  EXPECT_FALSE(w.failed());
  return bytesOf(path);
}

// A writer open on a fresh file with one JSON schema, for the tests below.
struct OpenWriter {
  mcap::Writer w;
  std::uint16_t schema = 0;
  OpenWriter(const std::string& path, const mcap::Writer::Options& opt) {
    std::string error;
    EXPECT_TRUE(w.open(path, opt, error)) << error;
    schema = w.addSchema("test.A", "jsonschema", R"({"type":"object"})");
  }
};

// A chunk also closes once it spans chunk_seconds of log time: a run killed
// mid-way loses at most that much of a slow channel.
TEST(Mcap, AChunkClosesAfterItsTimeLimit) {
  const std::string path = tempFile("chunk_seconds.mcap");
  mcap::Writer::Options opt;
  opt.chunk_seconds = 1.0;
  OpenWriter o(path, opt);
  mcap::Writer& w = o.w;
  const auto c = w.addChannel(o.schema, "/slow", "json");
  for (int k = 0; k <= 100; ++k) w.write(c, 100000000ULL * k, "{}");  // 10 s at 10 Hz, a few kB
  w.close();
  const mcap::File f = mcap::readFile(path);
  EXPECT_EQ(f.messages.size(), 101u);
  EXPECT_GE(f.chunks, 9);
  EXPECT_LE(f.chunks, 11);
}

// The chunks compressed on the writer's own thread make the same file as
// the caller compressing them.
TEST(Mcap, TheBackgroundWriterWritesTheSameBytes) {
  const std::string a = writeSample(tempFile("bg_on.mcap"), 3000, 4096, true, true);
  const std::string b = writeSample(tempFile("bg_off.mcap"), 3000, 4096, true, false);
  EXPECT_GT(a.size(), 10000u);
  EXPECT_EQ(a, b);
}

TEST(Mcap, AChannelWithChunksOfItsOwnIsReadBackWholeAndInOrder) {
  const std::string path = tempFile("own_chunks.mcap");
  mcap::Writer::Options opt;
  opt.chunk_bytes = 2048;
  OpenWriter ow(path, opt);
  mcap::Writer& w = ow.w;
  const auto shared = w.addChannel(ow.schema, "/shared", "json");
  const auto own = w.addChannel(ow.schema, "/own", "json", {}, true);
  for (int k = 0; k < 600; ++k) {
    w.write(shared, 1000000ULL * k, "{\"s\":" + std::to_string(k) + "}");
    if (k % 10 == 9) w.write(own, 1000000ULL * (k - 9), "{\"o\":" + std::to_string(k / 10) + "}");
  }
  w.close();
  const mcap::File f = mcap::readFile(path);
  EXPECT_TRUE(f.complete) << f.recovery;
  const auto ids = mcap::channelIds(f);
  int o = 0, sh = 0;
  for (const auto& m : f.messages) {
    if (m.channel_id == ids.at("/own")) {
      EXPECT_EQ(m.data, "{\"o\":" + std::to_string(o) + "}");
      EXPECT_EQ(m.log_time_ns, 10000000ULL * o);
      ++o;
    } else {
      EXPECT_EQ(m.data, "{\"s\":" + std::to_string(sh++) + "}");
    }
  }
  EXPECT_EQ(o, 60);
  EXPECT_EQ(sh, 600);
  EXPECT_GE(f.chunks, 2) << "a chunk stream of each";
}

TEST(Mcap, TheReaderReadsBackWhatTheWriterWrote) {
  std::size_t sizes[2] = {0, 0};
  for (bool compress : {true, false}) {
    const std::string path = tempFile(compress ? "zstd.mcap" : "plain.mcap");
    const std::string bytes = writeSample(path, 1000, 4096, compress);
    const mcap::File f = mcap::readFile(path);
    EXPECT_TRUE(f.complete) << f.recovery;
    EXPECT_EQ(f.library, "capstan");
    ASSERT_EQ(f.schemas.size(), 1u);
    EXPECT_EQ(f.schemas.begin()->second.name, "test.A");
    EXPECT_EQ(f.schemas.begin()->second.encoding, "jsonschema");
    ASSERT_EQ(f.channels.size(), 2u);
    const auto ids = mcap::channelIds(f);
    ASSERT_TRUE(ids.count("/a") && ids.count("/b"));
    EXPECT_EQ(f.channels.at(ids.at("/a")).metadata.at("unit"), "m");
    ASSERT_EQ(f.messages.size(), 1000u + 334u);
    EXPECT_GT(f.chunks, 3) << "4 kB chunks";
    int k = 0;
    for (const auto& m : f.messages) {
      if (m.channel_id != ids.at("/a")) continue;
      EXPECT_EQ(m.data, "{\"k\":" + std::to_string(k) + "}");
      EXPECT_EQ(m.log_time_ns, 1000000ULL * k);
      EXPECT_EQ(m.sequence, static_cast<unsigned>(k));
      ++k;
    }
    EXPECT_EQ(k, 1000);
    ASSERT_EQ(f.metadata.size(), 1u);
    EXPECT_EQ(f.metadata[0].values.at("seed"), "7");
    sizes[compress ? 0 : 1] = bytes.size();
  }
  // The chunks' records shrink (the message indexes beside them do not).
  EXPECT_LT(sizes[0] + 20000, sizes[1]) << "zstd " << sizes[0] << " bytes, plain " << sizes[1];
}

TEST(Mcap, TheCrcIsTheZlibOne) {
  EXPECT_EQ(mcap::crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(mcap::crc32("", 0), 0u);
}

// Cut after every k-th byte: never an exception past the header, and the
// messages read are those of the chunks wholly before the cut, in order.
TEST(Mcap, AFileCutAnywhereGivesBackItsWholeChunks) {
  const std::string path = tempFile("cut.mcap");
  const std::string bytes = writeSample(path, 600, 2048, true);
  const mcap::File whole = mcap::readBytes(bytes, "whole");
  std::size_t last_count = 0;
  for (std::size_t cut = 60; cut < bytes.size(); cut += 97) {
    mcap::File f;
    ASSERT_NO_THROW(f = mcap::readBytes(std::string_view(bytes).substr(0, cut), "cut")) << "cut at " << cut;
    EXPECT_FALSE(f.complete && cut < bytes.size() - 8) << "cut at " << cut;
    EXPECT_LE(f.recovered_bytes, cut);
    ASSERT_LE(f.messages.size(), whole.messages.size());
    for (std::size_t i = 0; i < f.messages.size(); ++i) ASSERT_EQ(f.messages[i].data, whole.messages[i].data);
    EXPECT_GE(f.messages.size(), last_count) << "more bytes never give fewer messages";
    last_count = f.messages.size();
    if (!f.complete) {
      EXPECT_NE(f.recovery.find("recovered"), std::string::npos) << f.recovery;
    }
  }
  EXPECT_GT(last_count, whole.messages.size() / 2);
  // Half the file: about half the messages, and the reader says so.
  const mcap::File half = mcap::readBytes(std::string_view(bytes).substr(0, bytes.size() / 2), "half");
  EXPECT_FALSE(half.complete);
  EXPECT_GT(half.messages.size(), whole.messages.size() / 4);
  EXPECT_LT(half.messages.size(), whole.messages.size());
  EXPECT_NE(half.recovery.find("whole chunks"), std::string::npos) << half.recovery;
}

// A flipped byte: an error that names the byte, or (a byte the messages do
// not depend on: an index, the summary) the same messages. Never a crash.
TEST(Mcap, AFlippedByteIsAnErrorNamingItsOffsetOrChangesNothing) {
  const std::string path = tempFile("flip.mcap");
  const std::string bytes = writeSample(path, 300, 2048, true);
  const mcap::File whole = mcap::readBytes(bytes, "whole");
  int errors = 0;
  for (std::size_t at = 0; at < bytes.size(); at += 7) {
    std::string damaged = bytes;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x5A);
    try {
      const mcap::File f = mcap::readBytes(damaged, "damaged.mcap");
      ASSERT_LE(f.messages.size(), whole.messages.size());
      for (std::size_t i = 0; i < f.messages.size(); ++i) {
        if (f.messages[i].data != whole.messages[i].data) {
          // Only a message's own bytes in an uncompressed... never here: the CRC covers them.
          ADD_FAILURE() << "flip at " << at << " changed message " << i << " unnoticed";
          break;
        }
      }
    } catch (const ConfigError& e) {
      ++errors;
      const std::string what = e.what();
      EXPECT_NE(what.find("damaged.mcap"), std::string::npos) << what;
      EXPECT_NE(what.find("byte "), std::string::npos) << what;
    }
  }
  EXPECT_GT(errors, 10);
}

// A chunk that claims more records than it can hold is refused before
// anything is allocated for them (a fuzzer found the 4 GB one).
TEST(Mcap, AChunkClaimingAHugeSizeIsRefusedNotAllocated) {
  const std::string path = tempFile("huge.mcap");
  std::string bytes = writeSample(path, 50, 1 << 20, true);
  std::size_t at = 8;
  while (at + 9 <= bytes.size() && bytes[at] != 0x06) {
    std::uint64_t len = 0;
    for (int i = 7; i >= 0; --i) len = (len << 8) | static_cast<unsigned char>(bytes[at + 1 + i]);
    at += 9 + len;
  }
  ASSERT_LT(at + 9 + 24, bytes.size()) << "no chunk";
  for (const std::uint64_t claim : {std::uint64_t(1) << 40, std::uint64_t(1) << 32, std::uint64_t(100) << 20, std::uint64_t(5000)}) {
    std::string damaged = bytes;
    for (int i = 0; i < 8; ++i) damaged[at + 9 + 16 + i] = static_cast<char>((claim >> (8 * i)) & 0xFF);  // uncompressed_size
    try {
      mcap::readBytes(damaged, "huge.mcap");
      ADD_FAILURE() << "a chunk claiming " << claim << " bytes was read";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("byte " + std::to_string(at)), std::string::npos) << e.what();
    }
  }
}

TEST(Mcap, NotAnMcapFileIsOneClearError) {
  try {
    mcap::readBytes("name,value\n1,2\n", "log.csv");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not an MCAP file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(mcap::readFile(tempFile("does_not_exist.mcap")), ConfigError);
}

TEST(JsonValue, ParsesWhatTheLogsWrite) {
  const JsonValue v = JsonValue::parse(R"({"t":1.5,"p":[1e-3,-2,null],"ok":true,"s":"a\"b\u00e9","o":{"x":[]}})");
  EXPECT_DOUBLE_EQ(v.get("t")->number(), 1.5);
  ASSERT_EQ(v.get("p")->items().size(), 3u);
  EXPECT_DOUBLE_EQ(v.get("p")->items()[0].number(), 1e-3);
  EXPECT_TRUE(std::isnan(v.get("p")->items()[2].number()));
  EXPECT_TRUE(v.get("ok")->boolean());
  EXPECT_EQ(v.get("s")->string(), "a\"b\xc3\xa9");
  EXPECT_TRUE(v.get("o")->get("x")->items().empty());
  EXPECT_EQ(v.get("missing"), nullptr);
}

TEST(JsonValue, RefusesBrokenTextNamingTheByte) {
  for (const char* bad : {"{", "{\"a\":}", "[1,]", "{\"a\" 1}", "tru", "\"open", "[1 2]", "01x", "{} x", "-"}) {
    try {
      JsonValue::parse(bad);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("byte "), std::string::npos) << bad << ": " << e.what();
    }
  }
  std::string deep(100, '[');
  EXPECT_THROW(JsonValue::parse(deep), std::invalid_argument);
  EXPECT_THROW(JsonValue::parse("\"x\"").number(), std::invalid_argument);
}

}  // namespace
}  // namespace capstan::engine

namespace capstan::engine {
namespace {

// A log written before the /ticks blocks (format 2: every channel every tick
// as JSON) still reads back tick by tick.
TEST(McapRunLog, AFormatTwoLogStillReadsBack) {
  const std::string path = tempFile("format2.mcap");
  {
    mcap::Writer w;
    std::string error;
    ASSERT_TRUE(w.open(path, mcap::Writer::Options{}, error)) << error;
    const auto s = w.addSchema("any", "jsonschema", R"({"type":"object"})");
    std::map<std::string, std::uint16_t> ch;
    for (const char* t : {"/wrist/right/wrench", "/wrist/left/wrench", "/arm/right/joints", "/arm/left/joints", "/arm/right/poses",
                          "/arm/left/poses", "/estimate", "/pipeline"}) {
      ch[t] = w.addChannel(s, t, "json");
    }
    w.addMetadata("capstan", {{"format", "capstan-run-log 2"}, {"backend", "sim"}, {"control_rate_hz", "250"},
                              {"scenario", "old"}, {"scenario_file", ""}, {"hw_config_file", ""}, {"seed", "3"},
                              {"estimator", "two-sensor"}, {"motion", "search"}, {"knowledge", "perfect"}, {"version", "0"},
                              {"params", ""}, {"expected_obstacles", "[]"}, {"truth", "[]"}, {"obstacles", "[]"}});
    const std::string pose = R"({"position":[0.4,-0.1,0.2],"orientation":[0,1,0,0]})";
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t t = 4000000ULL * k;
      const std::string ts = std::to_string(0.004 * k);
      for (const char* arm : {"right", "left"}) {
        w.write(ch[std::string("/wrist/") + arm + "/wrench"], t,
                R"({"t":)" + ts + R"(,"raw":{"force":[0.5,)" + std::to_string(k) + R"(,2.5],"torque":[0,0,0.1]},"sample_time":)" + ts +
                    R"(,"sequence":)" + std::to_string(k) + "}");
        w.write(ch[std::string("/arm/") + arm + "/joints"], t, R"({"position":[0,1,2,3,4,5,6],"velocity":[0,0,0,0,0,0,0]})");
        w.write(ch[std::string("/arm/") + arm + "/poses"], t,
                R"({"tcp":)" + pose + R"(,"sensor":)" + pose + R"(,"twist":[0,0.02,0,0,0,0]})");
      }
      w.write(ch["/estimate"], t, R"({"valid":true,"p":[0.1,0.2,0.3],"eigenvalues":[1e-8,2e-8,3e-8],"error_mm":[null,null,null]})");
      w.write(ch["/pipeline"], t, R"({"state":"search","primitive":"A","tension_right":2,"tension_left":2.1})");
    }
    w.close();
  }
  const McapRunLog log = readMcapRunLog(path);
  ASSERT_EQ(log.rows.size(), 3u);
  EXPECT_EQ(log.meta.seed, 3u);
  EXPECT_DOUBLE_EQ(log.rows[2].measurement.left.wrench_S.force_N.y(), 2.0);
  EXPECT_EQ(log.rows[1].measurement.right.q_rad.size(), 7);
  EXPECT_DOUBLE_EQ(log.rows[1].measurement.right.V_BT[1], 0.02);
  EXPECT_DOUBLE_EQ(log.rows[0].p_hat_B.z(), 0.3);
  EXPECT_EQ(log.rows[0].pipeline_state, "search");
  EXPECT_DOUBLE_EQ(log.rows[0].tension_L_N, 2.1);
}

}  // namespace
}  // namespace capstan::engine
