#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mapping/sqlite_db.h"

struct sqlite3_stmt;

namespace gnm {

// A prepared statement: bind (1-based), step, read columns (0-based), reset to reuse.
class SqliteStatement {
 public:
  SqliteStatement(SqliteDb& db, const std::string& sql);
  ~SqliteStatement();
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;

  SqliteStatement& bind(int index, std::int64_t value);
  SqliteStatement& bind(int index, int value) {
    return bind(index, static_cast<std::int64_t>(value));
  }
  SqliteStatement& bind(int index, double value);
  SqliteStatement& bind(int index, const std::string& value);
  SqliteStatement& bindBlob(int index, const void* data, std::size_t bytes);
  SqliteStatement& bindNull(int index);

  // Runs one step: true when a row is available, false when done.
  bool step();
  // Runs to completion, expecting no rows.
  void run();
  void reset();

  bool isNull(int column) const;
  std::int64_t int64(int column) const;
  double real(int column) const;
  std::string text(int column) const;
  std::vector<unsigned char> blob(int column) const;

 private:
  SqliteDb& db_;
  std::string sql_;
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace gnm
