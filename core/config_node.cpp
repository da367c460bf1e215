#include "core/config_node.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/text.h"

namespace gnm {
namespace {

std::string formatNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string quoted(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + excerpt(n.Scalar()) + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

std::string joinOptions(const std::vector<std::string>& options) {
  std::string out;
  for (const std::string& o : options) {
    if (!out.empty()) out += " | ";
    out += o;
  }
  return out;
}

// How deep a config file may nest: deeper is not a config but an attack on the parser's stack.
constexpr int kMaxDepth = 64;

// yaml-cpp keeps both entries of a repeated key and node[key] answers the first, so a second
// `defaults:` block would be dropped without a word: every mapping is checked for repeats.
void rejectDuplicateKeys(const YAML::Node& node, const std::string& file, const std::string& path,
                         int depth) {
  if (depth > kMaxDepth)
    throw ConfigError(file, node.Mark().line + 1, path,
                      "nested deeper than " + std::to_string(kMaxDepth) + " levels");
  if (node.IsMap()) {
    std::map<std::string, int> seen;  // key -> 1-based line
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
      const int line = kv.first.Mark().line + 1;
      const std::string here = path.empty() ? excerpt(key) : path + "." + excerpt(key);
      const auto [it, fresh] = seen.emplace(key, line);
      if (!fresh)
        throw ConfigError(file, line, here,
                          "duplicate key (first at line " + std::to_string(it->second) +
                              "); each key may appear once in a mapping");
      rejectDuplicateKeys(kv.second, file, here, depth + 1);
    }
  } else if (node.IsSequence()) {
    std::size_t i = 0;
    for (const auto& item : node)
      rejectDuplicateKeys(item, file, path + "[" + std::to_string(i++) + "]", depth + 1);
  }
}

}  // namespace

bool NumberRange::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string NumberRange::describe() const {
  const bool has_lo = lo > -1e299;
  const bool has_hi = hi < 1e299;
  if (!has_lo && !has_hi) return "a number";
  if (has_lo && !has_hi)
    return std::string("a number ") + (lo_open ? "> " : ">= ") + formatNumber(lo);
  if (!has_lo) return std::string("a number ") + (hi_open ? "< " : "<= ") + formatNumber(hi);
  return std::string("a number in ") + (lo_open ? "(" : "[") + formatNumber(lo) + ", " +
         formatNumber(hi) + (hi_open ? ")" : "]");
}

ConfigNode::ConfigNode(std::shared_ptr<const std::string> file, std::string path, YAML::Node node)
    : file_holder_(std::move(file)), file_(*file_holder_), path_(std::move(path)), node_(node) {}

ConfigNode ConfigNode::loadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw ConfigError(path, 0, "", "cannot open the file (does it exist and is it readable?)");
  std::stringstream text;
  text << in.rdbuf();
  return parseString(text.str(), path);
}

ConfigNode ConfigNode::parseString(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name, e.mark.line + 1, "", "broken YAML: " + e.msg);
  }
  ConfigNode node(std::make_shared<const std::string>(name), "", root);
  if (!root.IsMap()) node.fail("", "expected a YAML mapping of key: value at the top level");
  rejectDuplicateKeys(root, name, "", 0);
  return node;
}

int ConfigNode::line() const {
  const YAML::Mark m = node_.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

std::string ConfigNode::keyPath(const std::string& key) const {
  if (path_.empty()) return key;
  if (key.empty()) return path_;
  return path_ + "." + key;
}

int ConfigNode::lineOf(const std::string& key) const {
  if (!key.empty() && node_.IsMap()) {
    for (const auto& kv : node_) {
      if (kv.first.Scalar() == key) {
        const int l = kv.first.Mark().line;
        if (l >= 0) return l + 1;
      }
    }
  }
  return line();
}

void ConfigNode::fail(const std::string& key, const std::string& expected) const {
  throw ConfigError(file_, lineOf(key), keyPath(key), expected);
}

bool ConfigNode::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  if (node_.IsMap())
    for (const auto& kv : node_) out.push_back(kv.first.Scalar());
  return out;
}

void ConfigNode::allowOnly(std::initializer_list<const char*> keys) const {
  allowOnly(std::vector<std::string>(keys.begin(), keys.end()));
}

void ConfigNode::allowOnly(const std::vector<std::string>& allowed) const {
  for (const std::string& k : keys()) {
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(k, "unknown key; expected one of: " + list);
    }
  }
}

ConfigNode ConfigNode::child(const std::string& key) const {
  if (!has(key)) fail(key, "missing required section");
  const YAML::Node n = node_[key];
  if (!n.IsMap()) fail(key, "expected a mapping of key: value, got " + quoted(n));
  return ConfigNode(file_holder_, keyPath(key), n);
}

std::optional<ConfigNode> ConfigNode::optionalChild(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return child(key);
}

YAML::Node ConfigNode::scalar(const std::string& key, const char* what) const {
  if (!has(key)) fail(key, std::string("missing required key; expected ") + what);
  const YAML::Node n = node_[key];
  if (!n.IsScalar()) fail(key, std::string("expected ") + what + ", got " + quoted(n));
  return n;
}

double ConfigNode::number(const std::string& key, NumberRange range) const {
  const YAML::Node n = scalar(key, range.describe().c_str());
  double v = 0;
  if (!YAML::convert<double>::decode(n, v))
    fail(key, "expected " + range.describe() + ", got " + quoted(n));
  if (!range.contains(v))
    fail(key, "expected " + range.describe() + ", got " + excerpt(n.Scalar()));
  return v;
}

double ConfigNode::numberOr(const std::string& key, double fallback, NumberRange range) const {
  return has(key) ? number(key, range) : fallback;
}

int ConfigNode::integer(const std::string& key, NumberRange range) const {
  const std::string what = "an integer" + range.describe().substr(std::string("a number").size());
  const YAML::Node n = scalar(key, what.c_str());
  long v = 0;
  if (!YAML::convert<long>::decode(n, v)) fail(key, "expected " + what + ", got " + quoted(n));
  if (!range.contains(static_cast<double>(v)))
    fail(key, "expected " + what + ", got " + excerpt(n.Scalar()));
  return static_cast<int>(v);
}

int ConfigNode::integerOr(const std::string& key, int fallback, NumberRange range) const {
  return has(key) ? integer(key, range) : fallback;
}

bool ConfigNode::boolean(const std::string& key) const {
  const YAML::Node n = scalar(key, "true or false");
  bool v = false;
  if (!YAML::convert<bool>::decode(n, v)) fail(key, "expected true or false, got " + quoted(n));
  return v;
}

bool ConfigNode::booleanOr(const std::string& key, bool fallback) const {
  return has(key) ? boolean(key) : fallback;
}

std::string ConfigNode::string(const std::string& key) const {
  return scalar(key, "a string").Scalar();
}

std::string ConfigNode::stringOr(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string ConfigNode::choice(const std::string& key,
                               std::initializer_list<const char*> options) const {
  return choice(key, std::vector<std::string>(options.begin(), options.end()));
}

std::string ConfigNode::choice(const std::string& key,
                               const std::vector<std::string>& options) const {
  const std::string list = joinOptions(options);
  const std::string v = scalar(key, ("one of " + list).c_str()).Scalar();
  for (const std::string& o : options)
    if (v == o) return v;
  fail(key, "expected one of " + list + ", got '" + excerpt(v) + "'");
}

std::string ConfigNode::choiceOr(const std::string& key, const std::string& fallback,
                                 std::initializer_list<const char*> options) const {
  return has(key) ? choice(key, options) : fallback;
}

std::vector<double> ConfigNode::numbers(const std::string& key, std::size_t count,
                                        NumberRange range) const {
  const std::string what = "a list of " + std::to_string(count) + " numbers";
  if (!has(key)) fail(key, "missing required key; expected " + what);
  const YAML::Node n = node_[key];
  if (!n.IsSequence() || n.size() != count) fail(key, "expected " + what + ", got " + quoted(n));
  std::vector<double> out;
  for (const auto& item : n) {
    double v = 0;
    if (!item.IsScalar() || !YAML::convert<double>::decode(item, v) || !range.contains(v))
      fail(key, "expected " + what + " (each " + range.describe() + "), got " + quoted(item));
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> ConfigNode::strings(const std::string& key) const {
  if (!has(key)) fail(key, "missing required key; expected a list of strings");
  const YAML::Node n = node_[key];
  if (!n.IsSequence()) fail(key, "expected a list of strings, got " + quoted(n));
  std::vector<std::string> out;
  for (const auto& item : n) {
    if (!item.IsScalar())
      fail(key, "expected a list of strings, got an entry that is " + quoted(item));
    out.push_back(item.Scalar());
  }
  return out;
}

}  // namespace gnm
