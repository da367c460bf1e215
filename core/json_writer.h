#pragma once

#include <string>
#include <vector>

namespace gnm {

// A small streaming JSON emitter for --json output: write keys and values in order, it places
// the commas and escapes strings. Misuse (a value without a key inside an object) throws.
class JsonWriter {
 public:
  JsonWriter& beginObject();
  JsonWriter& endObject();
  JsonWriter& beginArray();
  JsonWriter& endArray();
  JsonWriter& key(const std::string& k);
  JsonWriter& value(const std::string& v);
  JsonWriter& value(const char* v) { return value(std::string(v)); }
  JsonWriter& value(double v);
  JsonWriter& value(int v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(long long v);
  JsonWriter& value(unsigned long long v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(long v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& null();
  JsonWriter& numbers(const std::vector<double>& v);
  template <typename T>
  JsonWriter& field(const std::string& k, const T& v) {
    key(k);
    return value(v);
  }

  const std::string& str() const { return out_; }
  static std::string escape(const std::string& s);

 private:
  void beforeValue();
  enum class Scope { kObject, kArray };
  std::vector<Scope> stack_;
  std::vector<bool> first_;
  bool after_key_ = false;
  std::string out_;
};

}  // namespace gnm
