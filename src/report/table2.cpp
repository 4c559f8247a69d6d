#include "cdcsynth/report/table2.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/units.hpp"

namespace cdcsynth {
namespace {

bool same(const std::optional<double>& a, const std::optional<double>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || std::fabs(*a - *b) < 1e-12;
}

}  // namespace

ResultGrid make_grid(const std::vector<RunResult>& runs) {
  ResultGrid g;
  auto column_of = [&](const SimulationCase& c) {
    for (size_t i = 0; i < g.columns.size(); ++i)
      if (g.columns[i].controller == c.controller && same(g.columns[i].tbeta_s, c.tbeta_s)) return i;
    std::string label = c.controller;
    if (c.tbeta_s) label += " T_beta=" + format_duration(*c.tbeta_s);
    g.columns.push_back({c.controller, c.tbeta_s, label});
    return g.columns.size() - 1;
  };
  auto payload_of = [&](double m) {
    for (size_t i = 0; i < g.payloads.size(); ++i)
      if (std::fabs(g.payloads[i] - m) < 1e-12) return i;
    g.payloads.push_back(m);
    return g.payloads.size() - 1;
  };
  std::vector<std::pair<size_t, size_t>> where;
  for (const RunResult& r : runs) where.emplace_back(payload_of(r.c.payload_kg), column_of(r.c));
  g.cells.assign(g.payloads.size(), std::vector<const RunResult*>(g.columns.size(), nullptr));
  for (size_t i = 0; i < runs.size(); ++i) g.cells[where[i].first][where[i].second] = &runs[i];
  return g;
}

namespace {
std::vector<MetricField> fields_where(MetricField::Where where) {
  std::vector<MetricField> out;
  for (const MetricField& f : metric_fields())
    if (f.where == where) out.push_back(f);
  return out;
}
}  // namespace

std::vector<MetricField> table_metrics() { return fields_where(MetricField::TableII); }
std::vector<MetricField> extra_metrics() { return fields_where(MetricField::Extra); }

TableReference load_table_reference(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("--reference", "cannot read " + path);
  TableReference ref;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream row(line);
    std::string payload, metric, controller, tbeta, value;
    if (!(row >> payload)) continue;
    if (!(row >> metric >> controller >> tbeta >> value))
      throw InputError(path, line_no, "row", "expected `payload_kg metric controller tbeta_ms value`");
    const auto p = parse_real(payload), v = parse_real(value);
    const auto tb = tbeta == "-" ? std::optional<double>(-1.0) : parse_real(tbeta);
    if (!p || !v || !tb) throw InputError(path, line_no, "row", "payload, tbeta_ms and value must be numbers");
    metric_field(metric);  // rejects unknown metric names
    ref[{*p, metric, controller, *tb}] = *v;
  }
  return ref;
}

std::string table2_markdown(const std::vector<RunResult>& runs, const TableReference* reference,
                            const std::string& title) {
  const ResultGrid g = make_grid(runs);
  std::ostringstream o;
  o << "### " << title << "\n\n| payload | metric | unit |";
  for (const auto& c : g.columns) o << " " << c.label << " |";
  o << "\n|---|---|---|";
  for (size_t i = 0; i < g.columns.size(); ++i) o << "---|";
  o << "\n";
  auto row = [&](size_t p, const MetricField& m, bool with_reference) {
    std::string label;  // a '|' inside a cell would end it
    for (char ch : std::string(m.label)) label += ch == '|' ? std::string("\\|") : std::string(1, ch);
    o << "| " << g.payloads[p] << " kg | " << label << " | " << m.unit << " |";
    for (size_t c = 0; c < g.columns.size(); ++c) {
      const RunResult* r = g.cells[p][c];
      if (!r) { o << " |"; continue; }
      const double ours = r->metrics.*m.member;
      o << " " << format_number(ours);
      if (with_reference && reference) {
        const double tb = g.columns[c].tbeta_s ? std::round(*g.columns[c].tbeta_s * 1e6) / 1e3 : -1.0;
        const auto it = reference->find({g.payloads[p], m.key, g.columns[c].controller, tb});
        if (it != reference->end())
          o << " / " << format_number(it->second) << " (x" << format_number(ours / it->second, 3) << ")";
      }
      o << " |";
    }
    o << "\n";
  };
  for (size_t p = 0; p < g.payloads.size(); ++p) {
    for (const auto& m : table_metrics()) row(p, m, true);
    for (const auto& m : extra_metrics()) row(p, m, false);
  }
  if (reference) o << "\nCells read `ours / paper (x ratio ours/paper)`.\n";
  return o.str();
}

}  // namespace cdcsynth
