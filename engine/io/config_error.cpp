#include "engine/io/config_error.h"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace capstan::engine {

void requireReadableFile(const std::string& file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (!fs::exists(st)) throw ConfigError(file, "", "no such file");
  if (fs::is_directory(st)) throw ConfigError(file, "", "is a directory, not a file");
  std::ifstream in(file);
  if (!in) throw ConfigError(file, "", "cannot open the file (permissions?)");
}

std::string readConfigText(const std::string& file) {
  requireReadableFile(file);
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace capstan::engine
