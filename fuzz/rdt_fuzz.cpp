// libFuzzer target: Net F/T RDT datagrams (records and requests).
#include "engine/hardware/rdt_protocol.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace capstan::hardware;
  const std::size_t n = rdtRecordCount(size);
  for (std::size_t i = 0; i < n; ++i) {
    const RdtRecord r = decodeRdtRecord(data + i * rdt::kRecordSize);
    const auto back = encodeRdtRecord(r);
    for (std::size_t b = 0; b < rdt::kRecordSize; ++b) {
      if (back[b] != data[i * rdt::kRecordSize + b]) std::abort();  // the codec must round-trip
    }
  }
  RdtRequest req;
  decodeRdtRequest(data, size, req);
  return 0;
}
