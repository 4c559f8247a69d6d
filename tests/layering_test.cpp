// The layers of docs/architecture.md, checked on every #include: a file may include its own
// layer or a lower one, never a higher one, and never a sibling of the same rank.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.hpp"

namespace cdcsynth::test {
namespace {

// The one statement of the layer order (docs/architecture.md repeats it). Layers of equal
// rank are siblings: neither may include the other.
const std::map<std::string, int>& layer_rank() {
  static const std::map<std::string, int> rank{{"io", 0},      {"model", 1},    {"dynamics", 2}, {"control", 3},
                                               {"analysis", 4}, {"sim", 4},      {"codegen", 4},  {"schema", 5},
                                               {"studies", 6},  {"report", 7},   {"cli", 8}};
  return rank;
}

// What is wrong with `file_layer` including `included` ("cdcsynth/<layer>/..."), or "".
std::string include_violation(const std::string& file_layer, const std::string& included) {
  static const std::regex layered(R"(^cdcsynth/([a-z_]+)/)");
  std::smatch m;
  if (!std::regex_search(included, m, layered)) return "";  // a header of the same folder
  const auto& rank = layer_rank();
  const auto to = rank.find(m[1].str()), from = rank.find(file_layer);
  if (to == rank.end()) return "includes an unknown layer '" + m[1].str() + "'";
  if (from == rank.end()) return "lies in an unknown layer '" + file_layer + "'";
  if (to->second > from->second) return "includes the higher layer '" + to->first + "'";
  if (to->second == from->second && to->first != from->first)
    return "includes its sibling layer '" + to->first + "'";
  // Below studies the layers take typed inputs (model/run_inputs.hpp), never the Spec: the
  // one place a Spec becomes a RunInputs is run_inputs() in model/spec.hpp.
  if (included == "cdcsynth/model/spec.hpp" && from->first != "model" && from->second < rank.at("studies"))
    return "includes cdcsynth/model/spec.hpp: below studies a layer reads a RunInputs "
           "(cdcsynth/model/run_inputs.hpp), not the Spec";
  return "";
}

std::vector<std::string> tree_violations(const std::string& root) {
  namespace fs = std::filesystem;
  static const std::regex include_line(R"(^\s*#\s*include\s*\"([^\"]+)\")");
  std::vector<std::string> out;
  for (const std::string top : {"include/cdcsynth", "src"}) {
    for (const auto& entry : fs::recursive_directory_iterator(fs::path(root) / top)) {
      if (!entry.is_regular_file()) continue;
      const fs::path rel = fs::relative(entry.path(), fs::path(root) / top);
      const std::string layer = rel.begin()->string();
      if (rel.begin() == rel.end() || std::next(rel.begin()) == rel.end()) continue;  // no layer folder
      std::ifstream in(entry.path());
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        std::smatch m;
        if (!std::regex_search(line, m, include_line)) continue;
        const std::string why = include_violation(layer, m[1].str());
        if (!why.empty()) out.push_back(top + "/" + rel.string() + ":" + std::to_string(n) + ": " + why);
      }
    }
  }
  return out;
}

TEST(Layering, NoFileIncludesAHigherOrSiblingLayer) {
  const std::vector<std::string> v = tree_violations(CDCSYNTH_SOURCE_DIR);
  std::ostringstream all;
  for (const std::string& s : v) all << s << "\n";
  EXPECT_TRUE(v.empty()) << all.str();
}

TEST(Layering, TheCheckerSeesAnUpwardASiblingAndAnUnknownInclude) {
  EXPECT_NE(include_violation("analysis", "cdcsynth/schema/encode.hpp"), "");
  EXPECT_NE(include_violation("schema", "cdcsynth/studies/sweep.hpp"), "");
  EXPECT_EQ(include_violation("studies", "cdcsynth/schema/encode.hpp"), "");
  EXPECT_NE(include_violation("sim", "cdcsynth/analysis/analysis.hpp"), "");
  EXPECT_NE(include_violation("model", "cdcsynth/gui/window.hpp"), "");
  EXPECT_EQ(include_violation("report", "cdcsynth/analysis/analysis.hpp"), "");
  EXPECT_EQ(include_violation("io", "cdcsynth/io/errors.hpp"), "");
  EXPECT_EQ(include_violation("analysis", "search_space.hpp"), "");
  for (const char* below : {"dynamics", "control", "analysis", "sim", "codegen", "schema"})
    EXPECT_NE(include_violation(below, "cdcsynth/model/spec.hpp"), "") << below;
  for (const char* above : {"model", "studies", "report", "cli"})
    EXPECT_EQ(include_violation(above, "cdcsynth/model/spec.hpp"), "") << above;
  EXPECT_EQ(include_violation("sim", "cdcsynth/model/run_inputs.hpp"), "");
}

}  // namespace
}  // namespace cdcsynth::test
