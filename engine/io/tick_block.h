#pragma once

// The run log's every-tick record (docs/reference.md "Run logs"): blocks of
// consecutive control ticks, one protobuf message `capstan.TickBlock` each,
// on the MCAP channel /ticks. Each quantity is a packed `sint64` field of
// integer counts (value = count x quantum), component after component; each
// component's counts are delta-coded within the block (order 1: the first
// count, then differences; order 2: differences of those), so a block
// decodes on its own and smooth signals cost a byte or two a tick.
//
// Why: the JSON messages a tool plots cost 60 to 400 bytes a tick each; a
// run's every tick as JSON was 21 MB for configuration 1 and the CSV of it
// 29 MB; as blocks it is 1.5 MB. The quanta are far below what the cell
// resolves (10 uN is 1/500 of the simulated sensor's noise per sample,
// 0.1 urad is 0.05 um at the tool) and are checked by replay reproducing a
// run's classes, events and estimates within a micrometre.
//
// The wire format is protobuf's (varints, zigzag, length-delimited nested
// messages) and the schema a FileDescriptorSet (tickBlockDescriptorSet),
// so Foxglove, PlotJuggler and protobufjs decode the messages; the quanta
// and delta orders travel in the channel's metadata (tickBlockLayoutJson).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace capstan::engine::tick_block {

/// One quantity: a packed sint64 field of a block message.
struct Series {
  int field;                ///< protobuf field number.
  const char* name;         ///< field name.
  int width;                ///< components per tick (0: as many as the arm's joints).
  double quantum;           ///< value of one count, in `unit`.
  int order;                ///< delta order within the block (0, 1 or 2).
  const char* unit;
  const char* description;
};

/// The block's own series (time, the truth's validity and end tensions), an
/// arm's (ArmTicks, for the right and the left arm), the engine's outputs
/// (EngineTicks) and one truth element's (TruthTicks).
const std::vector<Series>& topSeries();
const std::vector<Series>& armSeries();
const std::vector<Series>& engineSeries();
const std::vector<Series>& truthSeries();

/// One message's series values, tick-major: values[s][t * width + c].
struct Group {
  std::vector<std::vector<double>> values;
};

/// A text that changed at a tick of the block (the first tick always has one).
struct TextChange {
  std::uint32_t tick = 0;
  std::string text;
};

/// One block in memory, as written and as read back (values quantised).
struct Block {
  std::uint64_t first_tick = 0;  ///< the run's tick index of the block's first tick.
  std::uint32_t ticks = 0;
  Group top, right, left, engine;
  std::vector<Group> truth;      ///< one per truth element (the metadata's order).
  std::vector<TextChange> pipeline_state, primitive;
};

/// An empty block's groups sized for `truth_elements` truth elements.
Block emptyBlock(std::size_t truth_elements);

/// The block as a `capstan.TickBlock` message. Values that are not finite
/// become 0 (their validity travels in a series of its own); values beyond
/// 2^62 counts are clamped.
std::string encode(const Block& block);
/// A message read back. Throws std::invalid_argument naming the byte offset
/// within the message and the field for a malformed one (a varint that runs
/// on, a length past the end, a wrong wire type, a series whose count is not
/// ticks x width, a missing series); never reads out of bounds.
Block decode(std::string_view message);

/// The schema: a google.protobuf.FileDescriptorSet of capstan/tick_block.proto.
const std::string& descriptorSet();
inline constexpr const char* kSchemaName = "capstan.TickBlock";
/// Every series' unit, quantum, delta order and meaning, as JSON (the
/// channel's metadata "layout").
std::string layoutJson();

}  // namespace capstan::engine::tick_block
