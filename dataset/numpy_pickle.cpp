#include "dataset/numpy_pickle.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace gnm {
namespace {

// Pickle opcodes (Lib/pickle.py).
constexpr char kProto = '\x80', kGlobal = 'c', kBinInt1 = 'K', kBinInt = 'J', kMark = '(',
               kTuple = 't', kTuple1 = '\x85', kTuple3 = '\x87', kReduce = 'R', kBuild = 'b',
               kNone = 'N', kNewTrue = '\x88', kNewFalse = '\x89', kShortBinBytes = 'C',
               kBinBytes = 'B', kBinUnicode = 'X', kEmptyDict = '}', kSetItems = 'u', kStop = '.';

class PickleWriter {
 public:
  void op(char c) { out_ += c; }
  void global(const char* module, const char* name) {
    op(kGlobal);
    out_ += module;
    out_ += '\n';
    out_ += name;
    out_ += '\n';
  }
  void int32(std::int64_t v) {
    if (v >= 0 && v < 256) {
      op(kBinInt1);
      out_ += static_cast<char>(v);
      return;
    }
    if (v < INT32_MIN || v > INT32_MAX) throw std::length_error("pickle: integer out of range");
    op(kBinInt);
    le32(static_cast<std::uint32_t>(static_cast<std::int32_t>(v)));
  }
  void unicode(const std::string& s) {
    op(kBinUnicode);
    le32(static_cast<std::uint32_t>(s.size()));
    out_ += s;
  }
  void bytes(const void* data, std::size_t n) {
    if (n < 256) {
      op(kShortBinBytes);
      out_ += static_cast<char>(n);
    } else {
      op(kBinBytes);
      le32(static_cast<std::uint32_t>(n));
    }
    out_.append(static_cast<const char*>(data), n);
  }
  void le32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out_ += static_cast<char>((v >> (8 * i)) & 0xff);
  }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

void writeArray(PickleWriter& w, const PickleArray& a) {
  std::size_t count = 1;
  for (std::size_t s : a.shape) count *= s;
  if (count != a.data.size())
    throw std::invalid_argument("pickle: array shape does not match its data");
  // _reconstruct(ndarray, (0,), b'b')
  w.global("numpy.core.multiarray", "_reconstruct");
  w.global("numpy", "ndarray");
  w.int32(0);
  w.op(kTuple1);
  w.bytes("b", 1);
  w.op(kTuple3);
  w.op(kReduce);
  // __setstate__((1, shape, dtype('<f8'), False, raw bytes))
  w.op(kMark);
  w.int32(1);
  w.op(kMark);
  for (std::size_t s : a.shape) w.int32(static_cast<std::int64_t>(s));
  w.op(kTuple);
  w.global("numpy", "dtype");
  w.unicode("f8");
  w.op(kNewFalse);
  w.op(kNewTrue);
  w.op(kTuple3);
  w.op(kReduce);
  w.op(kMark);
  w.int32(3);
  w.unicode("<");
  w.op(kNone);
  w.op(kNone);
  w.op(kNone);
  w.int32(-1);
  w.int32(-1);
  w.int32(0);
  w.op(kTuple);
  w.op(kBuild);
  w.op(kNewFalse);
  std::string raw(a.data.size() * sizeof(double), '\0');
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, &a.data[i], sizeof bits);
    for (int b = 0; b < 8; ++b) raw[i * 8 + b] = static_cast<char>((bits >> (8 * b)) & 0xff);
  }
  w.bytes(raw.data(), raw.size());
  w.op(kTuple);
  w.op(kBuild);
}

}  // namespace

std::string pickleArrayDict(const std::vector<std::pair<std::string, PickleArray>>& arrays) {
  PickleWriter w;
  w.op(kProto);
  w.str() += '\x03';
  w.op(kEmptyDict);
  if (!arrays.empty()) {
    w.op(kMark);
    for (const auto& [name, array] : arrays) {
      w.unicode(name);
      writeArray(w, array);
    }
    w.op(kSetItems);
  }
  w.op(kStop);
  return w.str();
}

void writeNumpyPickle(const std::string& path,
                      const std::vector<std::pair<std::string, PickleArray>>& arrays) {
  const std::string data = pickleArrayDict(arrays);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
  if (!out) throw std::runtime_error("failed writing " + path);
}

}  // namespace gnm
