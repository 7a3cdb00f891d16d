// The source tree's own rules, read from the files: the libraries speak in fields, never in a
// front end's flag names (docs/design.md, "Fields and spellings"): no string literal in lib/,
// optimize/, fit/, engine/ or studies/ names a CLI flag; a field is named with Field() and each front end
// spells it (the CLI's --masses, Python's masses), which is checked too. And the project
// documents its own model: nothing cites a document outside the repository, every docs/model.md
// section a comment cites exists, and installed headers carry no project history.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "tandemtune/core/text.hpp"

namespace tandemtune {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The libraries' folders, each below the ones after it.
constexpr const char* kLibraries[] = {"lib", "optimize", "fit", "engine", "studies"};

// Each library includes its own headers and those of the libraries it is built on, by their
// prefixes (tandemtune/<library>/); an installed header includes no internal one; the core's
// internal headers are included only by the in-tree libraries' sources, never by a public header.
TEST(Layering, EachLibraryIncludesOnlyWhatItIsBuiltOn) {
  const std::map<std::string, std::set<std::string>> allowed = {
      {"lib", {"core", "core/internal"}},
      {"optimize", {"core", "optimize"}},
      {"fit", {"core", "fit"}},
      {"engine", {"core", "core/internal", "optimize", "fit", "engine"}},
      {"studies", {"core", "core/internal", "optimize", "fit", "engine", "studies"}},
      {"mpi", {"core", "optimize", "fit", "engine", "mpi"}},
  };
  const std::regex include(R"re(#include "tandemtune/([a-z]+(?:/internal)?)/[a-z_0-9]+\.hpp")re");
  const std::regex unprefixed(R"re(#include "tandemtune/[a-z_0-9]+\.hpp")re");
  std::size_t includes = 0;
  for (const auto& [library, prefixes] : allowed) {
    const fs::path folder = fs::path(TANDEMTUNE_SOURCE_DIR) / library;
    ASSERT_TRUE(fs::is_directory(folder)) << folder;
    for (const auto& entry : fs::recursive_directory_iterator(folder)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".cpp" && ext != ".hpp") continue;
      const std::string where = fs::relative(entry.path(), TANDEMTUNE_SOURCE_DIR).string();
      const bool installed = where.find("/include/") != std::string::npos;
      const std::string text = Slurp(entry.path());
      EXPECT_FALSE(std::regex_search(text, unprefixed))
          << where << " includes a bare tandemtune/ header";
      for (auto it = std::sregex_iterator(text.begin(), text.end(), include);
           it != std::sregex_iterator(); ++it, ++includes) {
        const std::string prefix = (*it)[1];
        EXPECT_TRUE(prefixes.count(prefix)) << where << " includes " << (*it)[0];
        if (installed) {
          EXPECT_EQ(prefix.find("internal"), std::string::npos)
              << where << " includes " << (*it)[0];
        }
      }
    }
  }
  EXPECT_GT(includes, 200u);
}

TEST(Layering, NoLibrarySourceNamesACliFlag) {
  // A string literal holding "--" and a letter: a flag's spelling ("--masses", " --keep-at-bound").
  const std::regex flag(R"re("(?:[^"\\]|\\.)*--[a-z](?:[^"\\]|\\.)*")re");
  // A pointer to the CLI command that prints the schema, in the comment a scenario file starts
  // with: documentation of the tool, the same whoever writes the file.
  const std::string allowed = "tandemtune scenario --schema";
  std::vector<std::string> found;
  for (const char* library : kLibraries) {
    for (const auto& entry :
         fs::recursive_directory_iterator(fs::path(TANDEMTUNE_SOURCE_DIR) / library)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".cpp" && ext != ".hpp" && ext != ".in") continue;
      std::ifstream in(entry.path());
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        const std::size_t code = line.find_first_not_of(' ');
        if (code != std::string::npos && line.compare(code, 2, "//") == 0) continue;
        if (std::regex_search(line, flag) && line.find(allowed) == std::string::npos) {
          found.push_back(fs::relative(entry.path(), TANDEMTUNE_SOURCE_DIR).string() + ":" +
                          std::to_string(n) + ": " + line);
        }
      }
    }
  }
  for (const std::string& f : found) ADD_FAILURE() << f;
  EXPECT_TRUE(found.empty());
}

TEST(Layering, EachFrontEndSpellsTheFieldsItsOwnWay) {
  const Spellings cli = {{"masses", "--masses"}, {"keep_at_bound", "--keep-at-bound"}};
  const Spellings python = {{"keep_at_bound", "keep_at_bound=True"}};
  const std::string message =
      Field("masses") + ": give at least one mass, or fit with " + Field("keep_at_bound");
  EXPECT_EQ(cli.Spell(message), "--masses: give at least one mass, or fit with --keep-at-bound");
  EXPECT_EQ(python.Spell(message),
            "masses: give at least one mass, or fit with keep_at_bound=True");
  EXPECT_EQ(cli.Spell("no field here"), "no field here");
  EXPECT_EQ(cli.Spell(""), "");
  // A field no table names stays its bare name; a marker cut short is left as it is.
  EXPECT_EQ(cli.Spell(Field("rules") + " x"), "rules x");
  EXPECT_EQ(cli.Spell("a \x1emasses"), "a \x1emasses");
  // An echoed input cannot hold a marker: Echo escapes the control characters.
  EXPECT_EQ(cli.Spell(Echo(Field("masses"))), "\\x1emasses\\x1f");
}

// The project documents its own model: nothing cites a document outside the repository, every
// docs/model.md section a comment cites exists, and installed headers carry no project history.
TEST(SourceTree, CitesOnlyItsOwnModelAndItsHeadersCarryNoHistory) {
  const fs::path root(TANDEMTUNE_SOURCE_DIR);
  const std::string model = Slurp(root / "docs" / "model.md");
  std::set<std::string> sections;
  const std::regex heading(R"(\n## ([0-9]+)\. )");
  for (auto it = std::sregex_iterator(model.begin(), model.end(), heading);
       it != std::sregex_iterator(); ++it) {
    sections.insert((*it)[1]);
  }
  for (const char* s : {"1", "2", "3", "4", "5", "8"}) EXPECT_TRUE(sections.count(s)) << s;
  const std::regex cite(R"(docs/model\.md §([0-9]+))");
  std::size_t citations = 0;
  for (const char* folder :
       {"lib", "optimize", "fit", "engine", "studies", "apps", "docs", "scripts"}) {
    for (const auto& e : fs::recursive_directory_iterator(root / folder)) {
      if (!e.is_regular_file()) continue;
      const std::string text = Slurp(e.path());
      EXPECT_EQ(text.find("SPEC"), std::string::npos) << e.path();
      EXPECT_EQ(text.find("../shared"), std::string::npos) << e.path();
      for (auto it = std::sregex_iterator(text.begin(), text.end(), cite);
           it != std::sregex_iterator(); ++it, ++citations) {
        EXPECT_TRUE(sections.count((*it)[1])) << e.path() << " cites §" << (*it)[1];
      }
      const std::string path = e.path().string();
      if (path.find("/include/") != std::string::npos) {
        EXPECT_FALSE(std::regex_search(text, std::regex(R"([Ii]ssues? [0-9])"))) << e.path();
      }
    }
  }
  EXPECT_GT(citations, 20u);
}

}  // namespace
}  // namespace tandemtune
