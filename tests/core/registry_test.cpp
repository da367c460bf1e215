#include "core/registry.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace gnm {
namespace {

TEST(Registry, FindsWhatWasAddedInOrderAndListsTheNames) {
  Registry<int> r("driver");
  r.add("sim", 1);
  r.add("process", 2);
  r.add("tello", 3);
  ASSERT_NE(r.find("process"), nullptr);
  EXPECT_EQ(*r.find("process"), 2);
  EXPECT_EQ(r.find("castle"), nullptr);
  EXPECT_EQ(r.names(), (std::vector<std::string>{"sim", "process", "tello"}));
  EXPECT_EQ(r.listed(), "sim, process or tello");
}

TEST(Registry, ANameAddedTwiceIsRefusedNamingIt) {
  Registry<int> r("controller");
  r.add("authors", 1);
  try {
    r.add("authors", 2);
    FAIL() << "a duplicate name was accepted";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "controller 'authors' is registered twice");
  }
  EXPECT_EQ(*r.find("authors"), 1);
  EXPECT_THROW(r.add("", 3), std::logic_error);
}

}  // namespace
}  // namespace gnm
