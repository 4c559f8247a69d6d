#pragma once
// The printouts of every command (text for people, JSON for machines), in one layer: the
// layers below compute, these functions only present. JSON objects come from encode.hpp.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/studies/synthesis.hpp"
#include "cdcsynth/sim/simulation.hpp"
#include "cdcsynth/studies/validation.hpp"

namespace cdcsynth {

/// `analyze` / `check`: the human-readable analysis (units on every number).
/// `command` names the command in the header line ("analyze" or "check").
std::string format_analysis(const AnalysisResult& result, const std::string& command = "analyze");
/// `analyze --summary`, `check --summary`: per T_beta and lemma variant the four bounds and
/// the verdict of each result, then the overall verdict and the nearest fix; a few lines
/// for a robot of any size (2 + 1 + 3 lines per T_beta + 2 or 3).
std::string format_analysis_summary(const AnalysisResult& result, const std::string& command = "analyze");
/// The bounds at the nominal point (nominal.hpp), the (result, variant) they prove empty and
/// what would change them; "" when `nominal` has no runs.
std::string format_nominal(const NominalCheck& nominal);
/// The same in two lines at most (`--summary`).
std::string format_nominal_summary(const NominalCheck& nominal);
/// `analyze --json`: to_json(result), plus the first T_beta's bounds and conditions at the top
/// level (docs/json.md).
std::string analysis_json(const AnalysisResult& result);

/// `synth`: the plain summary, the Markdown report and the JSON.
std::string format_synthesis(const SynthesisResult& r);
std::string synthesis_markdown(const SynthesisResult& r, const std::string& command_line);
std::string synthesis_json(const SynthesisResult& r);

/// `simulate --validate`: per controller and T_beta the worst ||s||/gamma, per lemma variant
/// the worst neighbourhood ratios, loud warnings on violations; and the same as JSON.
std::string format_validation(const ValidationReport& report, const Spec& spec);
nlohmann::json validation_json(const ValidationReport& report);

/// `simulate`: the runs as a table (one column per controller and T_beta, one block per
/// payload), `>gamma` marking a theorem's ||s|| claim exceeded.
std::string simulation_table_text(const std::vector<RunResult>& runs, double gamma);
/// `simulate --json`: the sampling setup and every run with its metrics.
nlohmann::json simulation_json(const Spec& spec, const std::vector<RunResult>& runs, const SamplingFlag& flag);
/// One warning per run and joint whose peak torque exceeds the joint's limit.
std::vector<std::string> torque_limit_warnings(const Spec& spec, const std::vector<RunResult>& runs);

}  // namespace cdcsynth
