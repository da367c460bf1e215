#include "core/errors.h"

namespace gnm {
namespace {
std::string format(const std::string& file, int line, const std::string& key,
                   const std::string& expected) {
  std::string where = file;
  if (line > 0) where += ":" + std::to_string(line);
  return where + ": " + (key.empty() ? std::string() : key + ": ") + expected;
}
}  // namespace

ConfigError::ConfigError(std::string file, int line, std::string key, std::string expected)
    : InputError(format(file, line, key, expected)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      expected_(std::move(expected)) {}

}  // namespace gnm
