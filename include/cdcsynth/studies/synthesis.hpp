#pragma once
// Gain synthesis (`cdcsynth synth`): find gains that Theorem 1 (39), Corollary 1 (48),
// Theorem 2 (60) or Corollary 2 (69) certify with the bounds N, M (N_inf, M_inf) computed
// for those very gains, subject to the sampled-data margin (k_s + k_o/Delta) T_alpha <= m
// and the joint torque limits at the uncertainty corners, and optimise an objective.
//
// Structure (docs/synthesis.md): the bounds depend on (K_v, K_p, k_s, gamma, T_beta) but
// not on (k_o, Delta), so the search is outer over the first group (grid, then NLopt
// COBYLA in log coordinates) and inner in closed form over (Delta, k_o). The answer is
// re-verified by a fresh run_analysis with the spec's full budget before it is reported.
#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/sim/simulation.hpp"

namespace cdcsynth {

enum class SynthObjective { Bound, Torque, Ko };
const char* to_string(SynthObjective o);
SynthObjective parse_objective(const std::string& text);  // bound | torque | ko; InputError otherwise

/// The gains the synthesis may move. K_v and K_p move as one value for every joint.
enum class Gain { Kv, Kp, Ks, Ko, Gamma, Delta };
constexpr int kGainCount = 6;
const char* to_string(Gain g);  // "kv", "kp", "ks", "ko", "gamma", "delta"

struct GainRange {
  double lo = 0, hi = 0;
};

/// One simulated uncertainty corner of the torque constraint.
struct CornerRun {
  std::string corner;     // "+-+-+" (one sign per uncertain parameter)
  PlantPoint point;       // its relative errors and payload
  double tbeta = 0;       // s
  bool diverged = false;  // the simulation stopped (NumericalError); `note` says why
  std::string note;
  RunMetrics metrics;     // of the run (zero when it diverged)
};

/// Simulates `controller` (Theorem 1 or 2) with `gains` at T_beta on each corner of `run`'s
/// uncertainty set, `threads` at once; a run that diverges is reported in its CornerRun, not
/// thrown.
std::vector<CornerRun> simulate_corners(const RunInputs& run, const ProposedGains& gains,
                                        ControllerKind controller, double tbeta,
                                        const std::vector<PlantPoint>& corners, int threads);

struct SynthesisOptions {
  std::array<bool, kGainCount> vary{false, false, true, true, true, true};  // ks, ko, gamma, delta
  std::array<GainRange, kGainCount> range{{{2, 200}, {1, 1e4}, {1, 900}, {0, 1e6}, {0.005, 5}, {1e-4, 10}}};
  SynthObjective objective = SynthObjective::Bound;
  LemmaVariant variant = LemmaVariant::Split;
  std::vector<Result> results{Result::Theorem1, Result::Corollary1, Result::Theorem2, Result::Corollary2};  // --result
  std::vector<double> tbeta;     // s; empty: the spec's list (certified at every one)
  double margin = 1.0;           // (k_s + k_o/Delta) T_alpha <= margin
  double ko_factor = 1.01;       // k_o = factor x the sampled lower bound (strictly above it)
  long search_budget = 1500;     // evaluations per bound inside the search
  std::optional<long> final_budget;  // the verification's; unset: the spec's
  int grid_points = 0;           // initial design; 0: 32 per varied outer gain + 32
  int local_evaluations = 0;     // COBYLA evaluations; 0: 15 per varied outer gain + 10
  int round_digits = 5;          // significant digits of the reported gains (0: none)
  int active_corners = 4;        // corners simulated inside the search (all at the end)
  int threads = 2;
  bool simulate = true;          // false: the torque limits are not checked
  // The answer is re-verified with proven UPPER bounds (certify.hpp) and (Delta, k_o) chosen
  // from them; false (--no-certify): sampled lower bounds only, and nothing is called certified.
  bool certify = true;
  CertifyOptions certify_options;
  std::function<void(const std::string&)> progress;  // one line per event (stderr)
  // When no set is found: the bounds at the nominal point for the returned gains
  // (analysis/nominal.hpp), which prove what no gains of this variant can achieve.
  bool nominal = true;
  // --per-joint-gains: after the scalar search, K_v and K_p move per joint (docs/synthesis.md).
  bool per_joint = false;
};

/// The closed-form inner choice of (Delta, k_o) for one result, given its bounds.
struct InnerChoice {
  bool feasible = false;
  double delta = 0, ko = 0;        // rad/s, rad/s^2
  double ko_lower = 0;             // rad/s^2, k_o must exceed it (all T_beta)
  std::optional<double> ko_upper;  // rad/s^2 (theorems only)
  double margin_value = 0;         // (k_s + k_o/Delta) T_alpha at the choice
  double margin_needed = 0;        // the least margin any (Delta, k_o) in range achieves
  double violation = 0;            // log of the worst constraint ratio (> 0 infeasible)
  std::string blocking;            // the constraint that fails and by how much
};

/// Bounds of one result at every T_beta (N, M or N_inf, M_inf).
struct ResultBounds {
  std::vector<double> N, M;
};

struct InnerProblem {
  bool theorem = false;       // (39)/(60) with an upper side; else a corollary
  double gamma = 0, ks = 0, rho = 0, talpha = 0, margin = 1, ko_factor = 1.01;
  GainRange delta_range;
  std::optional<double> fixed_delta, fixed_ko;  // the gains not varied
  bool smallest_delta = true;                   // else `delta_stretch` in [0, 1] picks it
  double delta_stretch = 0;
};
InnerChoice choose_delta_ko(const InnerProblem& p, const ResultBounds& b);

/// The guaranteed tracking bounds of a result's neighbourhood: on ||x - x_d||_2 (the
/// `bound` objective) and on ||e||_2 (rad).
struct GuaranteedBound {
  double state = 0, position = 0;
};
GuaranteedBound guaranteed_bound(const Neighbourhood& nb);

struct SynthesisResult {
  bool feasible = false;
  std::string spec_path;
  SynthesisOptions options;  // as used (progress cleared)
  ProposedGains gains;       // the synthesized set (the spec's when infeasible)
  std::optional<Result> result;  // the result the gains were chosen for (none: no candidate had one)
  std::string result_key() const { return result ? result_info(*result).key : ""; }      // "corollary1"
  std::string result_label() const { return result ? result_info(*result).label : ""; }  // "Corollary 1 (48)"
  double objective = 0;      // m (bound), N m (torque), rad/s^2 (ko)
  std::string objective_unit;
  GuaranteedBound bound;
  InnerChoice choice;        // from the verification's bounds
  std::vector<double> N, M;  // per T_beta, from the verification
  // Infeasible: N, M are the search's sampled bounds, or (true) the verification's proven upper
  // bounds (infinite where none was proven), when the verification is what failed.
  bool bounds_verified = false;
  AnalysisResult verification;  // the fresh run_analysis of the final set
  CheckOutcome check;
  // The named result holds at every T_beta of `verification` with the proven upper bounds
  // (false with --no-certify; `sampled_pass` then says whether the sampled bounds pass).
  bool certified = false;
  bool sampled_pass = false;
  bool torque_checked = false, torque_ok = false;
  std::vector<CornerRun> corners;  // every corner, every T_beta, for the final set
  std::vector<double> torque_limits;  // N m per joint (+inf: none)
  std::string blocking;      // infeasible: the constraint that blocks and by how much
  long candidates = 0, bound_evaluations = 0;
  int search_rounds = 0;
  double inflation_N = 1, inflation_M = 1;  // search bounds scaled to the full budget's
  double seconds_search = 0, seconds_verify = 0, seconds_simulate = 0;
  std::vector<std::string> log;  // the progress lines
  // Infeasible (options.nominal): the nominal check of `gains` at the smallest gamma of the
  // range as the what-if (nominal.hpp); null otherwise.
  std::shared_ptr<const NominalCheck> nominal;
};

/// Runs the synthesis. Throws InputError for empty ranges, a varied gain whose range is
/// not positive, ks range reaching margin/T_alpha, and everything run_analysis rejects.
SynthesisResult synthesize(const Spec& spec, const SynthesisOptions& options);

/// The spec text with `gains:` (and `sampling:` when `tbeta` differs from the spec's, and
/// `uncertainty:` when the payload range was overridden) replaced by the given values;
/// everything else, comments included, kept. Relative URDF/CSV paths are rewritten
/// relative to `out_path`'s folder. The result loads back to exactly these gains.
std::string spec_with_gains(const std::string& spec_text, const std::string& spec_path,
                            const std::string& out_path, const Spec& spec,
                            const ProposedGains& gains, const std::vector<double>& tbeta,
                            const std::string& header_comment);

}  // namespace cdcsynth
