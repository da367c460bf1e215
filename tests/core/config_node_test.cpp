#include "core/config_node.h"

#include <gtest/gtest.h>

namespace gnm {
namespace {

ConfigError errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ConfigError";
  return ConfigError("", 0, "", "");
}

TEST(ConfigNode, ReadsTypedValues) {
  const auto n = ConfigNode::parseString("a: 1.5\nb: 3\nc: yes\nd: hello\ne: [1, 2]\n", "t.yaml");
  EXPECT_DOUBLE_EQ(n.number("a"), 1.5);
  EXPECT_EQ(n.integer("b"), 3);
  EXPECT_TRUE(n.boolean("c"));
  EXPECT_EQ(n.string("d"), "hello");
  EXPECT_EQ(n.numbers("e", 2), (std::vector<double>{1, 2}));
  EXPECT_DOUBLE_EQ(n.numberOr("missing", 7.0), 7.0);
}

TEST(ConfigNode, BrokenYamlNamesTheLine) {
  const auto e = errorOf([] { ConfigNode::parseString("a: 1\nb: [1, 2\nc: 3\n", "bad.yaml"); });
  EXPECT_EQ(e.file(), "bad.yaml");
  EXPECT_GE(e.line(), 2);
  EXPECT_NE(std::string(e.what()).find("broken YAML"), std::string::npos);
}

TEST(ConfigNode, UnknownKeyNamesKeyAndLine) {
  const auto n = ConfigNode::parseString("a: 1\nsub:\n  x: 1\n  typo: 2\n", "f.yaml");
  const auto e = errorOf([&] { n.child("sub").allowOnly({"x"}); });
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.key(), "sub.typo");
  EXPECT_NE(e.expected().find("unknown key"), std::string::npos);
  EXPECT_EQ(std::string(e.what()).rfind("f.yaml:4: sub.typo: ", 0), 0u) << e.what();
}

TEST(ConfigNode, WrongTypeSaysWhatWasExpected) {
  const auto n = ConfigNode::parseString("speed: fast\nlist: 3\n", "f.yaml");
  const auto e = errorOf([&] { n.number("speed", NumberRange::positive()); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_NE(e.expected().find("a number > 0"), std::string::npos) << e.what();
  EXPECT_NE(e.expected().find("'fast'"), std::string::npos);
  const auto e2 = errorOf([&] { n.numbers("list", 2); });
  EXPECT_EQ(e2.line(), 2);
}

TEST(ConfigNode, MissingKeyPointsAtItsSection) {
  const auto n = ConfigNode::parseString("a: 1\ncam:\n  w: 2\n", "f.yaml");
  const auto e = errorOf([&] { n.child("cam").integer("height"); });
  EXPECT_EQ(e.key(), "cam.height");
  EXPECT_NE(e.expected().find("missing required key"), std::string::npos);
  EXPECT_EQ(e.line(), 3);
}

TEST(ConfigNode, OutOfRangeNamesTheInterval) {
  const auto n = ConfigNode::parseString("fov: 230\nneg: -1\n", "f.yaml");
  const auto e = errorOf([&] { n.number("fov", NumberRange::leftOpen(0, 200)); });
  EXPECT_NE(e.expected().find("a number in (0, 200]"), std::string::npos) << e.what();
  const auto e2 = errorOf([&] { n.number("neg", NumberRange::positive()); });
  EXPECT_EQ(e2.line(), 2);
}

TEST(ConfigNode, ChoiceListsTheOptions) {
  const auto n = ConfigNode::parseString("drive: tank\n", "f.yaml");
  const auto e = errorOf([&] { n.choice("drive", {"differential", "ackermann"}); });
  EXPECT_NE(e.expected().find("differential | ackermann"), std::string::npos);
}

TEST(ConfigNode, IntegerRejectsFractions) {
  const auto n = ConfigNode::parseString("w: 1.5\n", "f.yaml");
  EXPECT_THROW(n.integer("w"), ConfigError);
}

TEST(ConfigNode, TopLevelMustBeAMapping) {
  EXPECT_THROW(ConfigNode::parseString("- 1\n- 2\n", "f.yaml"), ConfigError);
  EXPECT_THROW(ConfigNode::loadFile("/nonexistent/robot.yaml"), ConfigError);
}

}  // namespace
}  // namespace gnm
