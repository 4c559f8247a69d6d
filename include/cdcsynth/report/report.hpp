#pragma once
// `cdcsynth report SPEC --out DIR`: the analysis and the simulation of a spec as
//   DIR/report.json  every number of the report (the single source),
//   DIR/report.md    rendered from report.json's text alone (report_markdown),
//   DIR/*.svg        gnuplot figures (convergence of the bounds, the certified and attained
//                    bounds per held-sample cell, the paper's Figures 4-6, ||s(t)|| against gamma).
// Keys and derivations: docs/report.md.
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cdcsynth/analysis/certify.hpp"
#include "cdcsynth/model/spec.hpp"

namespace cdcsynth {

struct ReportOptions {
  std::optional<long> budget;     // evaluations per bound (unset: the spec's)
  std::optional<unsigned> seed;   // unset: the spec's
  int threads = 2;                // for the bounds
  // Proven upper bounds, as `analyze` (its defaults); false: sampled only, nothing certified.
  bool certify = true;
  CertifyOptions certify_options;
  std::string command_line;       // as the user typed it, for the header
  std::string date;               // UTC, ISO 8601; the caller reads the clock
  std::string spec_sha256;
  std::string sweep_dir;          // a finished sweep folder to summarise (may be empty)
  std::string sweep_link;         // the same folder relative to the report's folder
  bool plots = true;
};

/// Computes everything, writes report.json, report.md and the SVGs into `dir` (created).
/// Returns report.json's text. Throws InputError for bad input, NumericalError when the
/// analysis fails; a diverged simulation is reported, not thrown.
std::string write_report(const Spec& spec, const ReportOptions& options, const std::string& dir);

/// report.md from report.json's text; every number it prints is a value of that JSON,
/// formatted by report_number().
std::string report_markdown(const std::string& report_json_text);

/// How report.md prints a JSON number: integers below 1e9 in full, others with 4
/// significant digits.
std::string report_number(double value);
/// A JSON value as report.md prints it: a number by report_number(), anything else as
/// `null_text` (an unbounded interval end, a diverged run).
std::string report_value(const nlohmann::json& value, const char* null_text = "—");

}  // namespace cdcsynth
