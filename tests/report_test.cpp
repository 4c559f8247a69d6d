// The report: SHA-256 against FIPS 180-2, report.md's numbers are report.json's, the SVGs
// are well-formed XML with data, every linked figure exists.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "cdcsynth/report/report.hpp"
#include "cdcsynth/io/sha256.hpp"
#include "test_util.hpp"

namespace cdcsynth {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test::read;

TEST(Sha256, FipsTestVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // 55 and 56 bytes straddle the one-block padding limit.
  EXPECT_NE(sha256_hex(std::string(55, 'x')), sha256_hex(std::string(56, 'x')));
}

// One small report (budget 200), computed once per build and shared by the test processes.
const std::string& report_dir() {
  static const std::string dir = test::shared_fixture("report", [](const std::string& d) {
    const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
    ReportOptions o;
    o.budget = 200;
    o.certify_options.max_boxes = 200;  // certified, on a small budget
    o.command_line = "cdcsynth report (test)";
    o.date = "2000-01-01T00:00:00Z";
    o.spec_sha256 = sha256_file(spec.path);
    write_report(spec, o, d);
  });
  return dir;
}

// How many T_beta of the report have an N or M bound proven in every cell (worst_cell set):
// those get a per-cell figure. How many depends on the certifier's progress within the
// fixture's small box budget, so the figure tests count it from report.json.
int proven_cell_figures() {
  const json j = json::parse(read(fs::path(report_dir()) / "report.json"));
  int count = 0;
  for (const json& run : j["analysis"]["runs"]) {
    bool any = false;
    for (const auto& [variant, v] : run["variants"].items())
      for (const char* b : {"N", "M"})
        any = any || (v["bounds"].contains(b) && v["bounds"][b].contains("worst_cell") &&
                      !v["bounds"][b]["worst_cell"].is_null());
    count += any;
  }
  return count;
}

void collect_numbers(const json& j, std::set<std::string>& out) {
  if (j.is_number()) out.insert(report_number(j.get<double>()));
  if (j.is_structured())
    for (const auto& item : j) collect_numbers(item, out);
}

// Every numeric token of every table cell (numbers, or lists of numbers in brackets).
std::vector<std::string> table_numbers(const std::string& md) {
  std::vector<std::string> out;
  std::istringstream in(md);
  const std::regex number(R"(^-?[0-9]+(\.[0-9]+)?(e[+-][0-9]+)?$)");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("|", 0) != 0 || line.rfind("|---", 0) == 0) continue;
    std::string cleaned;
    for (char c : line) cleaned += (c == '|' || c == '[' || c == ']' || c == ',' || c == '*' || c == '/') ? ' ' : c;
    std::istringstream cells(cleaned);
    for (std::string token; cells >> token;)
      if (std::regex_match(token, number)) out.push_back(token);
  }
  return out;
}

TEST(Report, EveryNumberInTheMarkdownTablesIsAValueOfTheJson) {
  const std::string text = read(fs::path(report_dir()) / "report.json");
  const std::string md = read(fs::path(report_dir()) / "report.md");
  EXPECT_EQ(md, report_markdown(text));  // report.md is rendered from report.json alone
  std::set<std::string> values;
  collect_numbers(json::parse(text), values);
  const std::vector<std::string> cells = table_numbers(md);
  EXPECT_GT(cells.size(), 200u);
  for (const std::string& c : cells) EXPECT_TRUE(values.count(c)) << c << " is in report.md but not in report.json";
}

TEST(Report, ChangingAJsonValueChangesTheMarkdown) {
  json j = json::parse(read(fs::path(report_dir()) / "report.json"));
  json& n = j["analysis"]["runs"][0]["variants"]["tight"]["bounds"]["N"]["value"];
  const std::string before = "| tight | N | " + report_number(n.get<double>()) + " rad/s^2 |";
  EXPECT_NE(report_markdown(j.dump()).find(before), std::string::npos);
  n = 123456.5;
  const std::string md = report_markdown(j.dump());
  EXPECT_NE(md.find("| tight | N | 1.235e+05 rad/s^2 |"), std::string::npos);
  EXPECT_EQ(md.find(before), std::string::npos);
}

TEST(Report, HeaderMakesItReproducible) {
  const std::string md = read(fs::path(report_dir()) / "report.md");
  const std::string sha = sha256_file(test::source_path("specs/paper3dof.yaml"));
  for (const std::string& needle : {std::string("| spec SHA-256 | `") + sha + "` |", std::string("| seed | 1 |"),
                                    std::string("| budget | 200 evaluations"), std::string("cdcsynth report (test)"),
                                    std::string("2000-01-01T00:00:00Z"), std::string("## Errata applied"),
                                    std::string("## Conclusion"), std::string("only simulation supports")})
    EXPECT_NE(md.find(needle), std::string::npos) << needle;
}

// A small well-formedness check: tags balance, attributes are quoted, one root.
bool well_formed_xml(const std::string& s, std::string* why) {
  std::vector<std::string> stack;
  size_t i = 0, roots = 0;
  while ((i = s.find('<', i)) != std::string::npos) {
    if (s.compare(i, 4, "<!--") == 0) { i = s.find("-->", i); if (i == std::string::npos) return *why = "comment", false; continue; }
    if (s.compare(i, 9, "<![CDATA[") == 0) { i = s.find("]]>", i); if (i == std::string::npos) return *why = "cdata", false; continue; }
    if (s.compare(i, 2, "<?") == 0 || s.compare(i, 2, "<!") == 0) { i = s.find('>', i); continue; }
    size_t j = i + 1;
    char quote = 0;
    for (; j < s.size() && (quote || s[j] != '>'); ++j)
      if (s[j] == '"' || s[j] == '\'') quote = quote == s[j] ? 0 : (quote ? quote : s[j]);
    if (j >= s.size()) return *why = "unterminated tag", false;
    const std::string tag = s.substr(i + 1, j - i - 1);
    if (tag.empty()) return *why = "empty tag", false;
    if (tag[0] == '/') {
      const std::string name = tag.substr(1, tag.find_first_of(" \t\n") - 1);
      if (stack.empty() || stack.back() != name) return *why = "</" + name + "> closes " + (stack.empty() ? "nothing" : stack.back()), false;
      stack.pop_back();
    } else if (tag.back() != '/') {
      if (stack.empty()) ++roots;
      stack.push_back(tag.substr(0, tag.find_first_of(" \t\n")));
    }
    i = j + 1;
  }
  if (!stack.empty()) return *why = "<" + stack.back() + "> never closed", false;
  return roots == 1 || (*why = "not one root element", false);
}

TEST(Report, SvgFiguresAreWellFormedAndDrawData) {
  int figures = 0;
  // Some path that starts with `stroke` joins at least `points` points. The first series of
  // each panel is drawn in the palette's first colour; the per-cell figures colour each lemma
  // variant by its own palette entry (paper first) and draw only variants with proven cells,
  // so there a step line over the cells (far more points than an axis box's 4) in any colour
  // is the data.
  auto draws = [](const std::string& svg, const std::string& start, int points) {
    for (size_t at = svg.find(start); at != std::string::npos; at = svg.find(start, at + 1)) {
      const size_t d = svg.find("d='", at), end = svg.find('\'', d + 3);
      if (d == std::string::npos || end == std::string::npos) return false;
      if (std::count(svg.begin() + d, svg.begin() + end, 'L') >= points - 1) return true;
    }
    return false;
  };
  for (const auto& entry : fs::directory_iterator(report_dir())) {
    if (entry.path().extension() != ".svg") continue;
    ++figures;
    const std::string svg = read(entry.path());
    std::string why;
    EXPECT_TRUE(well_formed_xml(svg, &why)) << entry.path() << ": " << why;
    const bool cells = entry.path().filename().string().rfind("cells_", 0) == 0;
    EXPECT_TRUE(cells ? draws(svg, "<path stroke='rgb(", 11) : draws(svg, "<path stroke='rgb(  0, 114, 178)'", 3))
        << entry.path() << " has no data line";
  }
  // convergence per T_beta, tracking per controller and T_beta, ||s||, and a per-cell figure
  // for each T_beta where some N or M has a proven upper bound in every cell
  EXPECT_EQ(figures, 2 + 5 + 1 + proven_cell_figures());
  std::string why;
  EXPECT_FALSE(well_formed_xml("<svg><g></svg>", &why));
}

TEST(Report, EveryLinkedFigureExists) {
  const std::string md = read(fs::path(report_dir()) / "report.md");
  const std::regex link(R"(!\[[^\]]*\]\(([^)]+)\))");
  int links = 0;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), link); it != std::sregex_iterator(); ++it, ++links)
    EXPECT_TRUE(fs::exists(fs::path(report_dir()) / (*it)[1].str())) << (*it)[1].str();
  EXPECT_EQ(links, 2 + 5 + 1 + proven_cell_figures());
}

}  // namespace
}  // namespace cdcsynth
