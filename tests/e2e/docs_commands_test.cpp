// Runs the command lines that the README's tour and the example files' headers show, as written,
// with the real binary: a changed flag or file format breaks this test, not a reader. Commands
// sit between "docs-test: begin" and "docs-test: end" lines (CONTRIBUTING.md, "Tested docs").
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {
namespace fs = std::filesystem;

struct DocCommand {
  int line = 0;
  std::string text;              // as written, continuations joined
  std::set<int> ok_codes = {0};  // "# docs-test: exit 0|1" widens it
};

struct DocFile {
  fs::path path;  // relative to the source tree
  std::vector<DocCommand> commands;
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

// The marked commands of one file: YAML and Python headers lose their "#" comment prefix,
// Markdown blocks their ``` fences; comment lines are skipped; a trailing "\" continues a line.
std::vector<DocCommand> readCommands(const fs::path& file) {
  std::ifstream in(file);
  std::vector<DocCommand> out;
  const bool hash_comments = file.extension() != ".md";
  bool inside = false, continued = false;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find("docs-test: begin") != std::string::npos) {
      inside = true;
      continue;
    }
    if (line.find("docs-test: end") != std::string::npos) {
      inside = false;
      continue;
    }
    if (!inside) continue;
    std::string t = trim(line);
    if (hash_comments && t.rfind('#', 0) == 0) t = trim(t.substr(1));
    if (!continued && (t.empty() || t.rfind("```", 0) == 0 || t.rfind('#', 0) == 0)) continue;
    const bool more = !t.empty() && t.back() == '\\';
    if (more) t.pop_back();
    if (continued) {
      out.back().text += " " + trim(t);
    } else {
      out.push_back({n, trim(t)});
    }
    continued = more;
  }
  for (auto& c : out) {
    static const std::regex exit_mark(R"(#\s*docs-test:\s*exit\s+([0-9|]+)\s*$)");
    std::smatch m;
    if (std::regex_search(c.text, m, exit_mark)) {
      c.ok_codes.clear();
      std::stringstream codes(m[1].str());
      for (std::string code; std::getline(codes, code, '|');) c.ok_codes.insert(std::stoi(code));
    }
  }
  return out;
}

// The README and every text file under examples/ that has a marked block.
std::vector<DocFile> docFiles() {
  const fs::path root = GNM_SOURCE_DIR;
  std::vector<fs::path> candidates{"README.md"};
  for (const auto& e : fs::recursive_directory_iterator(root / "examples")) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".yaml" || ext == ".yml" || ext == ".md" || ext == ".py"))
      candidates.push_back(fs::relative(e.path(), root));
  }
  std::vector<DocFile> out;
  for (const auto& p : candidates) {
    auto commands = readCommands(root / p);
    if (!commands.empty()) out.push_back({p, std::move(commands)});
  }
  return out;
}

// The command as a shell runs it in the scratch folder: `gnm` (first word) and `build/cli/gnm`
// become this build's binary.
std::string forShell(const std::string& command) {
  const std::string bin = shellQuote(GNM_BINARY);
  std::string s =
      std::regex_replace(command, std::regex(R"((^|[;&|(]\s*)(build/cli/)?gnm\b)"), "$1" + bin);
  return s;
}

// A scratch folder that looks like the repository root to the commands: examples/ holds links
// to the shipped folders, and a copy of missions/ (the patrol writes its goal photo there).
fs::path scratchRoot(const std::string& name) {
  const fs::path root = GNM_SOURCE_DIR, dir = tempDir("docs_" + name);
  fs::create_directories(dir / "examples");
  for (const auto& e : fs::directory_iterator(root / "examples")) {
    const fs::path to = dir / "examples" / e.path().filename();
    if (e.path().filename() == "missions") {
      fs::copy(e.path(), to, fs::copy_options::recursive);
    } else if (e.path().filename() != "maps") {
      fs::create_directory_symlink(e.path(), to);
    }
  }
  return dir;
}

void PrintTo(const DocFile& d, std::ostream* os) { *os << d.path.string(); }

class DocsCommands : public ::testing::TestWithParam<DocFile> {};

TEST_P(DocsCommands, RunAsWritten) {
  const DocFile& doc = GetParam();
  std::string name = doc.path.string();
  for (char& c : name) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  const fs::path dir = scratchRoot(name);
  for (const auto& c : doc.commands) {
    const RunResult r = runCommand("cd " + shellQuote(dir.string()) + " && " + forShell(c.text));
    if (!c.ok_codes.count(r.exit_code)) {
      const std::string tail = r.out.size() > 2000 ? r.out.substr(r.out.size() - 2000) : r.out;
      FAIL() << doc.path.string() << ":" << c.line << ": `" << c.text << "` exited " << r.exit_code
             << " (in " << dir.string() << ")\n"
             << tail;
    }
  }
}

TEST(DocsCommands, TheReadmeAndThePatrolHaveMarkedCommands) {
  std::set<std::string> files;
  for (const auto& d : docFiles()) files.insert(d.path.string());
  EXPECT_TRUE(files.count("README.md"));
  EXPECT_TRUE(files.count("examples/missions/office_patrol.yaml"));
}

TEST(DocsCommands, ContinuationsCommentsAndExitMarksAreRead) {
  const fs::path f = tempDir("docs_parse") / "header.yaml";
  std::ofstream(f) << "# intro\n# docs-test: begin\n#   gnm a \\\n#       --b c\n#\n"
                      "#   # a comment\n#   gnm run x   # docs-test: exit 0|1\n"
                      "# docs-test: end\n#   gnm not-run\n";
  const auto c = readCommands(f);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].line, 3);
  EXPECT_EQ(c[0].text, "gnm a --b c");
  EXPECT_EQ(c[1].line, 7);
  EXPECT_EQ(c[1].ok_codes, (std::set<int>{0, 1}));
  EXPECT_EQ(forShell("gnm map info m && build/cli/gnm plan"),
            shellQuote(GNM_BINARY) + " map info m && " + shellQuote(GNM_BINARY) + " plan");
}

std::string paramName(const ::testing::TestParamInfo<DocFile>& info) {
  std::string s = info.param.path.string();
  for (char& c : s) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return s;
}

INSTANTIATE_TEST_SUITE_P(Files, DocsCommands, ::testing::ValuesIn(docFiles()), paramName);

}  // namespace
}  // namespace gnm::test
