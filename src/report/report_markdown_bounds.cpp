// report.md: the disturbance bounds (attained lower, proven upper, where each bound is decided)
// and the gain conditions on k_o. Rendered from report.json only, like report_markdown.cpp.
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdcsynth/analysis/conditions.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/report/report.hpp"
#include "report_internal.hpp"

namespace cdcsynth {
namespace {

using nlohmann::json;

std::string num(const json& v, const char* null_text = "—") { return report_value(v, null_text); }
std::string yes(bool b) { return b ? "yes" : "no"; }

void row(std::ostringstream& o, const std::vector<std::string>& cells) { markdown_row(o, cells); }
void table_head(std::ostringstream& o, const std::vector<std::string>& cells) { markdown_table_head(o, cells); }

const char* kBoundKeys[] = {"N", "M", "N_inf", "M_inf"};

// Lower, upper, gap and status of each bound at one T_beta (upper: "none" when not proven).
void certified_table(std::ostringstream& o, const json& run) {
  table_head(o, {"variant", "bound", "lower (attained)", "upper (proven)", "gap (upper − lower)/lower [1]", "status",
                 "boxes", "time [s]"});
  for (const auto& [v, va] : run.at("variants").items())
    for (const char* k : kBoundKeys) {
      const json& b = va.at("bounds").at(k);
      const std::string unit = b.at("unit") == "1" ? "" : " " + b.at("unit").get<std::string>();
      row(o, {v, k, num(b.at("value")) + unit + (b.at("vacuous").get<bool>() ? " (vacuous)" : ""),
              b.at("upper").is_number() ? num(b.at("upper")) + unit : "none", num(b.at("gap"), "—"),
              b.at("status").get<std::string>(), num(b.at("boxes")), num(b.at("certify_seconds"))});
    }
  o << "\n";
}

// Where each certified bound of N and M is decided: the held-sample cell with the largest
// proven upper bound, and how far the value attained there lies below it.
void worst_cells(std::ostringstream& o, const json& run) {
  std::ostringstream rows;
  for (const auto& [v, va] : run.at("variants").items())
    for (const char* k : kBoundKeys) {
      const json& w = va.at("bounds").at(k).at("worst_cell");
      if (w.is_null()) continue;
      markdown_row(rows, {v, k, "[" + num(w.at("t_lo_s")) + ", " + num(w.at("t_hi_s")) + "]", num(w.at("sample")),
                          num(w.at("upper")), num(w.at("lower")), num(w.at("gap"), "∞ (nothing attained there)")});
    }
  if (rows.str().empty()) return;
  o << "Where each certified bound is decided (its worst cell: the held-sample cell with the largest proven upper "
       "bound, the value attained in that cell and the gap between them):\n\n";
  table_head(o, {"variant", "bound", "worst cell t [s]", "held sample k", "upper there", "attained there",
                 "gap there [1]"});
  o << rows.str() << "\n";
}

}  // namespace

void bounds_tables(std::ostringstream& o, const json& j) {
  const bool proven = j.at("analysis").at("certify").get<bool>();
  o << "## Disturbance bounds N, M (37)–(38), N∞, M∞ (57)–(58)\n\n"
    << "`lower` is the largest value found by quasi-random sampling then local refinement (attained: a **lower "
       "bound** of the true maximum); "
    << (proven ? "`upper` is proven by interval branch and bound over the same set (`docs/analysis.md` §4a), "
                 "stopped at a relative gap of " + num(j.at("analysis").at("tol")) +
                     " (`converged`), at the box budget (`budget`), or at a tenth of it (`decided`: every "
                     "result that rests on the bound has no k_o already with the sampled lower bounds, so no "
                     "upper bound could change a verdict; `--certify-all` gives it the full budget). "
               : "no upper bound was computed (`--no-certify`). ")
    << "`vacuous` marks a maximum over a neighbourhood that contains every configuration.\n\n";
  for (const json& run : j.at("analysis").at("runs")) {
    o << "### T_β = " << num(run.at("tbeta_ms")) << " ms\n\n";
    certified_table(o, run);
    worst_cells(o, run);
    report_figure(o, j.at("plots"), "cells", &run.at("tbeta_s"));
    o << "Where each maximum was attained (the full point, with the parameter errors, is in report.json):\n\n";
    table_head(o, {"variant", "bound", "value", "t [s]", "q [rad]", "q' [rad/s]", "s [rad/s]", "payload [kg]",
                   "evaluations", "best at", "refined by"});
    for (const auto& [v, va] : run.at("variants").items())
      for (const char* k : kBoundKeys) {
        const json& b = va.at("bounds").at(k);
        const json& a = b.at("argmax");
        row(o, {v, k, num(b.at("value")), num(a.at("t")), report_list(a.at("q")), report_list(a.at("qd")),
                report_list(a.at("s")), num(a.at("payload_kg")), num(b.at("evaluations")), num(b.at("best_at")),
                b.at("refinement").get<std::string>()});
      }
    o << "\n";
    report_figure(o, j.at("plots"), "bounds", &run.at("tbeta_s"));
  }
}

void conditions_tables(std::ostringstream& o, const json& j) {
  const double ko = j.at("gains").at("ko");
  const bool proven = j.at("analysis").at("certify").get<bool>();
  o << "## Gain conditions on k_o\n\n"
    << "Each condition gives an interval for k_o from the bounds above: "
    << (proven ? "the interval and `certified` from the proven upper bounds; `sampled` is the same test with the "
                 "sampled lower bounds (optimistic, no guarantee). "
               : "here from the sampled lower bounds only (optimistic: nothing is certified). ")
    << "A result certifies the spec's gains when k_o = " << num(ko)
    << " rad/s² lies inside and the initial conditions hold.\n\n";
  for (const json& run : j.at("analysis").at("runs")) {
    o << "### T_β = " << num(run.at("tbeta_ms")) << " ms\n\n";
    table_head(o, {"condition", "variant", "k_o > [rad/s²]", "k_o < [rad/s²]", "non-empty", "contains k_o",
                   "initial conditions", "certified", "sampled: k_o in", "sampled: passes"});
    for (const ResultInfo& c : result_infos())
      for (const auto& [v, va] : run.at("variants").items()) {
        const json& k = va.at("conditions").at(c.key);
        const json& s = va.at("conditions_sampled").at(c.key);
        row(o, {k.at("label").get<std::string>(), v, num(k.at("lower"), "∞"), num(k.at("upper"), "∞"),
                yes(k.at("feasible")), yes(k.at("contains_ko")), yes(k.at("initial_ok")),
                std::string(k.at("certified").get<bool>() ? "**yes**" : "no") +
                    (k.at("vacuous").get<bool>() ? " (vacuous)" : ""),
                "(" + num(s.at("lower"), "∞") + ", " + num(s.at("upper"), "∞") + ")",
                s.at("sampled_pass").get<bool>() ? "yes" : "no"});
      }
    o << "\n";
  }
}

}  // namespace cdcsynth
