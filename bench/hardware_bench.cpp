// The hardware path's per-cycle costs: decoding an EgmRobot and encoding
// the EgmSensor answer (once per arm every 4 ms), decoding an RDT record
// (up to 7000 per second per sensor).
#include "engine/hardware/egm_messages.h"
#include "engine/hardware/protobuf_wire.h"
#include "engine/hardware/rdt_protocol.h"

#include <benchmark/benchmark.h>

namespace {

using namespace capstan::hardware;

// A full EgmRobot as a controller sends it: header, 6 + 1 joints, pose,
// clock, planned joints, states.
std::vector<std::uint8_t> robotMessage() {
  auto joints = [](int n) {
    WireWriter j;
    for (int i = 0; i < n; ++i) j.fixed64Double(1, 10.0 * i);
    return j.buffer();
  };
  WireWriter header, pos, quat, pose, clock, fb, planned, motor, mci, w;
  header.varint(1, 1234);
  header.varint(2, 4936);
  header.varint(3, 2);
  for (int i = 1; i <= 3; ++i) pos.fixed64Double(static_cast<std::uint32_t>(i), 100.0 * i);
  for (int i = 1; i <= 4; ++i) quat.fixed64Double(static_cast<std::uint32_t>(i), 0.5);
  pose.bytes(1, pos.buffer());
  pose.bytes(2, quat.buffer());
  clock.varint(1, 1700000000);
  clock.varint(2, 4000);
  fb.bytes(1, joints(6));
  fb.bytes(2, pose.buffer());
  fb.bytes(3, joints(1));
  fb.bytes(4, clock.buffer());
  planned.bytes(1, joints(6));
  planned.bytes(3, joints(1));
  motor.varint(1, 1);
  mci.varint(1, 3);
  w.bytes(1, header.buffer());
  w.bytes(2, fb.buffer());
  w.bytes(3, planned.buffer());
  w.bytes(4, motor.buffer());
  w.bytes(5, mci.buffer());
  w.fixed64Double(10, 12.5);
  return w.buffer();
}

void BM_EgmDecode(benchmark::State& state) {
  const auto bytes = robotMessage();
  EgmRobotMessage m;
  std::string error;
  for (auto _ : state) {
    benchmark::DoNotOptimize(decodeEgmRobot(bytes.data(), bytes.size(), m, error));
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes.size()));
}
BENCHMARK(BM_EgmDecode);

void BM_EgmSensorEncode(benchmark::State& state) {
  EgmSensorMessage s;
  s.planned_joints_deg = {1, 2, 3, 4, 5, 6};
  s.planned_external_deg = {7};
  s.speed_joints_deg_s = {1, 2, 3, 4, 5, 6};
  s.speed_external_deg_s = {7};
  for (auto _ : state) benchmark::DoNotOptimize(encodeEgmSensor(s));
}
BENCHMARK(BM_EgmSensorEncode);

void BM_RdtDecode(benchmark::State& state) {
  RdtRecord r;
  r.rdt_sequence = 5;
  r.counts = {1000000, -2000, 3, 4, 5, 6};
  const auto bytes = encodeRdtRecord(r);
  for (auto _ : state) benchmark::DoNotOptimize(decodeRdtRecord(bytes.data()));
}
BENCHMARK(BM_RdtDecode);

}  // namespace
