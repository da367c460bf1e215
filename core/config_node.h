#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/errors.h"

namespace gnm {

// The allowed interval of a number in a config file, with the words used in error messages.
struct NumberRange {
  double lo = -1e300;
  double hi = 1e300;
  bool lo_open = false;
  bool hi_open = false;

  static NumberRange any() { return {}; }
  static NumberRange positive() { return {0.0, 1e300, true, false}; }
  static NumberRange nonNegative() { return {0.0, 1e300, false, false}; }
  static NumberRange closed(double lo, double hi) { return {lo, hi, false, false}; }
  static NumberRange leftOpen(double lo, double hi) { return {lo, hi, true, false}; }

  bool contains(double v) const;
  std::string describe() const;  // "a number > 0", "a number in (0, 200]"
};

// A YAML mapping read from a file, with every lookup reporting errors as
// "file:line: dotted.key: expected ...". Unknown keys are errors: call allowOnly() once per
// section with every key the section understands.
class ConfigNode {
 public:
  // Parses a file; broken YAML becomes a ConfigError at the parser's line.
  static ConfigNode loadFile(const std::string& path);
  static ConfigNode parseString(const std::string& text, const std::string& name);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  int line() const;  // 1-based line of this node, 0 if unknown
  const YAML::Node& yaml() const { return node_; }

  bool has(const std::string& key) const;
  std::vector<std::string> keys() const;
  void allowOnly(std::initializer_list<const char*> keys) const;
  void allowOnly(const std::vector<std::string>& keys) const;

  ConfigNode child(const std::string& key) const;  // required mapping
  std::optional<ConfigNode> optionalChild(const std::string& key) const;

  double number(const std::string& key, NumberRange range = NumberRange::any()) const;
  double numberOr(const std::string& key, double fallback,
                  NumberRange range = NumberRange::any()) const;
  int integer(const std::string& key, NumberRange range = NumberRange::any()) const;
  int integerOr(const std::string& key, int fallback, NumberRange range = NumberRange::any()) const;
  bool boolean(const std::string& key) const;
  bool booleanOr(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string stringOr(const std::string& key, const std::string& fallback) const;
  std::string choice(const std::string& key, std::initializer_list<const char*> options) const;
  std::string choice(const std::string& key, const std::vector<std::string>& options) const;
  std::string choiceOr(const std::string& key, const std::string& fallback,
                       std::initializer_list<const char*> options) const;
  std::vector<double> numbers(const std::string& key, std::size_t count,
                              NumberRange range = NumberRange::any()) const;
  std::vector<std::string> strings(const std::string& key) const;

  // An error about `key` of this section (or the section itself when key is empty), placed at
  // the key's line when present.
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;

 private:
  ConfigNode(std::shared_ptr<const std::string> file, std::string path, YAML::Node node);
  std::string keyPath(const std::string& key) const;
  int lineOf(const std::string& key) const;
  YAML::Node scalar(const std::string& key, const char* what) const;

  std::shared_ptr<const std::string> file_holder_;
  std::string file_;
  std::string path_;
  YAML::Node node_;
};

}  // namespace gnm
