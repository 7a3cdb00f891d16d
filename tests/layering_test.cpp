// The libraries speak in fields, never in a front end's flag names (docs/design.md, "Fields and
// spellings"): no string literal in lib/, optimize/, fit/ or pipeline/ names a CLI flag; a field
// is named with Field() and each front end spells it (the CLI's --masses, Python's masses). And
// the spelling itself: a field in a message comes out as the front end's name, an unknown one as
// its bare name, and text without fields as it is.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "tandemtune/text.hpp"

namespace tandemtune {
namespace {

namespace fs = std::filesystem;

TEST(Layering, NoLibrarySourceNamesACliFlag) {
  // A string literal holding "--" and a letter: a flag's spelling ("--masses", " --keep-at-bound").
  const std::regex flag(R"re("(?:[^"\\]|\\.)*--[a-z](?:[^"\\]|\\.)*")re");
  // A pointer to the CLI command that prints the schema, in the comment a scenario file starts
  // with: documentation of the tool, the same whoever writes the file.
  const std::string allowed = "tandemtune scenario --schema";
  std::vector<std::string> found;
  for (const char* library : {"lib", "optimize", "fit", "pipeline"}) {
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

}  // namespace
}  // namespace tandemtune
