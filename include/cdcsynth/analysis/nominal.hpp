#pragma once
// Why a robot cannot be certified (issue 12, section 5): the four bounds N, M, N_inf, M_inf
// at the NOMINAL point of the uncertainty set (no parameter error, the smallest payload of
// the range), at the same gains, gamma, T_beta and lemma variants as the analysis.
//
// The nominal point belongs to the uncertainty set, so the true maximum over the whole set
// is at least the true maximum at that point, which is at least any value attained there
// (the sampled lower bound). Every condition of (39), (48), (60), (69) is monotone in N and
// M (a larger N or M never makes an empty interval non-empty), so a condition that is
// already empty with the nominal LOWER bounds is empty with the true bounds over the set:
// a proven impossibility, whatever k_o (and, for the corollaries, whatever k_s). A nominal
// condition that holds proves nothing (the uncertainty only makes the bounds larger).
// docs/analysis.md section 6.
#include <string>
#include <vector>

#include "cdcsynth/analysis/analysis.hpp"

namespace cdcsynth {

/// One nominal analysis: the spec as given, or one change of it (a smaller gamma, a smaller
/// T_beta, the drive train's armature removed).
struct NominalRun {
  std::string what;        // "as analysed" | "at gamma = 0.01 rad/s" | "at T_beta = 1 ms" | "without the armature"
  double gamma = 0;        // rad/s
  double tbeta = 0;        // s
  bool armature = false;   // the robot's armature is in the plant and the model
  AnalysisResult analysis; // sampled lower bounds only (certify = false), one T_beta
};

/// A (result, lemma variant) whose interval is empty at the nominal point: impossible.
struct NominalFailure {
  double tbeta = 0;  // s
  LemmaVariant variant = LemmaVariant::Split;
  Result result = Result::Theorem1;
  std::string because;  // the condition's empty_because with the nominal lower bounds
};

struct NominalCheck {
  double payload = 0;                // kg, the nominal payload (the range's lower end)
  std::vector<NominalRun> runs;      // the spec's gains, gamma, armature: one per analysed T_beta
  std::vector<NominalFailure> failures;  // every empty (result, variant), over every T_beta
  /// At some analysed T_beta every result of every analysed variant is empty: no k_o, k_s
  /// certifies the robot at these K_v, K_p and this gamma there.
  bool none_possible = false;
  double none_possible_tbeta = 0;    // s, the first such T_beta
  /// The changes, at the first T_beta with a failure, for the variants other than paper
  /// that fail there (none when only the paper variant fails).
  std::vector<NominalRun> what_if;
};

struct NominalOptions {
  bool what_if = true;           // compute the changes when something fails
  double gamma_factor = 0.1;     // the smaller gamma tried: gamma x factor
  double tbeta_factor = 0.1;     // the smaller T_beta: T_beta x factor, rounded to a multiple of T_alpha (>= T_alpha)
  bool toggle_armature = true;   // when the robot has an armature: the same without it
};

/// The set shrunk to its nominal point: no uncertain parameter, payload range [min, min].
UncertaintySet nominal_uncertainty(const UncertaintySet& set);

/// The nominal check of `inputs` (its gains, robot and uncertainty set's nominal point) with
/// the analysis options of `analysis` (budget, seed, kappa, threads, variants, T_beta list);
/// certification is off (lower bounds are what proves a failure). Throws what run_analysis throws.
NominalCheck nominal_check(const RunInputs& inputs, const AnalysisOptions& analysis,
                           const NominalOptions& options = {});

/// The nominal bound that decides whether result `result` is empty: M (Corollary 1), M_inf
/// (Corollary 2), and for the theorems the ratio of the lower to the upper side
/// N(1+Delta/gamma) M / ((k_s - rho)(Delta + gamma)) (>= 1: empty); with its name.
struct DecidingValue {
  std::string name;  // "M" | "M_inf" | "N(1+Delta/gamma)M/((k_s-rho)(Delta+gamma))" (and _inf)
  double value = 0;  // dimensionless; >= 1 means the interval is empty
};
DecidingValue deciding_value(const VariantAnalysis& va, Result result, const ProposedGains& gains, double rho);

}  // namespace cdcsynth
