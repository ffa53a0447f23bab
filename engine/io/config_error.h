#pragma once

#include <stdexcept>
#include <string>

namespace capstan::engine {

/// A bad configuration or input file: the message names the file, the field
/// and the value. Thrown at the boundary (loaders), never inside the tick.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, const std::string& field, const std::string& what)
      : std::runtime_error(file + ": " + (field.empty() ? "" : "field '" + field + "': ") + what),
        file_(file), field_(field) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  std::string field_;
};

/// Throws ConfigError unless `file` is a regular file we can open: names a
/// missing file, a directory, or one we may not read, as such.
void requireReadableFile(const std::string& file);
/// The whole text of a configuration file (requireReadableFile first).
std::string readConfigText(const std::string& file);

}  // namespace capstan::engine
