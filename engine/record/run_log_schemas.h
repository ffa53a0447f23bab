#pragma once

#include <string>
#include <vector>

namespace capstan::engine::run_log_schemas {

/// One channel of the MCAP run log: its topic, the JSON Schema of its
/// messages (units and frames in the fields' descriptions) and its name.
struct Channel {
  std::string topic;
  std::string schema_name;
  std::string schema;   ///< JSON Schema text.
  bool sim_only = false;  ///< only where there is a ground truth.
};

/// Every channel RunLogWriter writes, in order.
const std::vector<Channel>& channels();

}  // namespace capstan::engine::run_log_schemas
