#pragma once
// Damage to a map database as a bad sector or a stray write would do it, for the store's and the
// checker's tests.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "mapping/sqlite_db.h"
#include "mapping/sqlite_statement.h"

namespace gnm::test {

// Overwrites the first page of `table`'s b-tree in dir/graph.sqlite with garbage; the rest of the
// file is intact.
inline void smashTable(const std::filesystem::path& dir, const std::string& table) {
  int page = 0, page_size = 0;
  {
    SqliteDb db(dir / "graph.sqlite", SqliteDb::Access::kReadOnly);
    SqliteStatement q(db, "SELECT rootpage FROM sqlite_master WHERE name = ?");
    q.bind(1, table);
    ASSERT_TRUE(q.step());
    page = static_cast<int>(q.int64(0));
    SqliteStatement ps(db, "PRAGMA page_size");
    ASSERT_TRUE(ps.step());
    page_size = static_cast<int>(ps.int64(0));
  }
  std::fstream f(dir / "graph.sqlite", std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(page - 1) * page_size);
  const std::string junk(64, '\x5a');
  f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
}

}  // namespace gnm::test
