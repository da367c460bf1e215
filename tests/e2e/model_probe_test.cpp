// `gnm model probe` through the real binary: a random-weight GNM (the gnm_model CTest fixture)
// probed in a small generated office. It must run and score, the same for the same seed; the
// scores themselves say nothing here (the weights are random).
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {

namespace fs = std::filesystem;

std::string bundle() {
  const fs::path root = GNM_MODEL_FIXTURES;
  if (!fs::exists(root / "READY")) {
    const auto r = runCommand("bash " + shellQuote(sourcePath("tests/policy/make_fixtures.sh")) +
                              " " + shellQuote(GNM_PYTHON) + " " + shellQuote(root.string()));
    EXPECT_EQ(r.exit_code, 0) << r.out;
  }
  return (root / "crop" / "model.yaml").string();
}

const std::string& world() {
  static const std::string path = [] {
    const std::string p = (tempDir("model_probe_world") / "office.ot").string();
    const RunResult r = runGnm({"sim", "world", "generate", "--style", "office", "--seed", "4",
                                "--size", "9x7", "--out", p});
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return p;
  }();
  return path;
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(ModelProbe, ScoresEveryBucketForTheModelAndTheBaseline) {
  const std::vector<std::string> args = {
      "model",   "probe",     bundle(), "--world",    world(), "--robot",
      "locobot", "--states",  "2",      "--headings", "0,45",  "--laterals",
      "0.3",     "--stopped", "45",     "--seed",     "3"};
  auto r = runGnm(args);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* row :
       {"heading 0 deg", "heading 45 deg", "lateral 0.3 m", "stopped 45 deg", "turning >= 20"})
    EXPECT_NE(r.out.find(row), std::string::npos) << row << " in\n" << r.out;
  EXPECT_NE(r.out.find("| model"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| context"), std::string::npos) << r.out;

  auto json_args = args;
  json_args.push_back("--json");
  const RunResult j = runGnm(json_args);
  ASSERT_EQ(j.exit_code, 0) << j.out;
  EXPECT_EQ(j.out.rfind("{\"model\":", 0), 0u) << j.out;
  EXPECT_EQ(count(j.out, "\"kind\":"), 4) << "one bucket per kind and size: " << j.out;
  EXPECT_EQ(count(j.out, "\"continue_context\":{"), 5) << "four buckets and the pooled row";
  EXPECT_NE(j.out.find("\"places\":2"), std::string::npos) << j.out;
  EXPECT_NE(j.out.find("\"waypoint_index\":2"), std::string::npos) << "locobot's controller";
  EXPECT_EQ(count(j.out, "\"right_share\":null"), 2)
      << "only the unperturbed bucket (goal straight ahead) has no right way, for the model and "
         "the baseline: "
      << j.out;

  const RunResult again = runGnm(json_args);
  EXPECT_EQ(again.out, j.out) << "the same seed, the same states and scores";
}

TEST(ModelProbe, BadInputIsExit2WithOneLine) {
  const std::string b = bundle();
  const std::vector<std::vector<std::string>> bad = {
      {"model", "probe", b, "--world", "/nonexistent/w.ot", "--robot", "locobot"},
      {"model", "probe", "/nonexistent/m.yaml", "--world", world(), "--robot", "locobot"},
      {"model", "probe", b, "--world", world(), "--robot", "no_such_robot"},
      {"model", "probe", b, "--world", world(), "--robot", "locobot", "--headings", "ten"},
      {"model", "probe", b, "--world", world(), "--robot", "locobot", "--laterals", "0"},
      {"model", "probe", b, "--world", world(), "--robot", "locobot", "--headings", "200"},
      {"model", "probe", b, "--world", world(), "--robot", "locobot", "--waypoint", "9"},
  };
  for (const auto& args : bad) {
    const RunResult r = runGnm(args);
    EXPECT_EQ(r.exit_code, 2) << args[3] << " " << args.back() << ": " << r.out;
    EXPECT_NE(r.out.find("error"), std::string::npos) << r.out;
    EXPECT_EQ(count(r.out, "\n"), 1) << r.out;
  }
}

}  // namespace
}  // namespace gnm::test
