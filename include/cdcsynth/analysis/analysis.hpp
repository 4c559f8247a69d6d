#pragma once
// The whole formal analysis of a spec (`cdcsynth analyze` and `check`): lemma constants,
// disturbance bounds per T_beta and lemma variant, gain conditions (printed by
// report/printouts.hpp).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/analysis/bounds.hpp"
#include "cdcsynth/analysis/certify.hpp"
#include "cdcsynth/analysis/conditions.hpp"
#include "cdcsynth/analysis/lemma.hpp"
#include "cdcsynth/model/run_inputs.hpp"

namespace cdcsynth {

struct NominalCheck;  // nominal.hpp

struct AnalysisOptions {
  std::vector<double> tbeta;           // s; empty: the spec's list
  std::vector<LemmaVariant> variants = default_variants();
  std::optional<long> budget;          // evaluations per bound; unset: the spec's
  std::optional<unsigned> seed;
  std::optional<double> kappa;         // 1/s; unset: the spec's (or chosen to minimise epsilon)
  int threads = 2;
  double paper_budget_fraction = 0.1;  // the paper variant's bounds are vacuous: a tenth
  bool certify = false;                // prove upper bounds (certify.hpp); false: sampled only
  CertifyOptions certify_options;
  /// Called as each bound ends (the sampled ones, then the certified ones), from any worker
  /// thread, with the bounds done and the total: for progress on stderr. Unset: none.
  std::function<void(long done, long total)> progress;
};

struct VariantAnalysis {
  LemmaVariant variant;
  Neighbourhood ball, box;
  BoundResult N, M, N_inf, M_inf;
  std::array<GainCondition, 4> conditions;            // from the sampled LOWER bounds (optimistic)
  std::array<GainCondition, 4> certified_conditions;  // from the proven UPPER bounds
  /// The bound of this kind (a result reads result_info(r).n_bound and .m_bound).
  const BoundResult& bound(BoundKind k) const {
    return k == BoundKind::N ? N : k == BoundKind::M ? M : k == BoundKind::N_inf ? N_inf : M_inf;
  }
};

struct TbetaAnalysis {
  double tbeta;  // s
  std::vector<VariantAnalysis> variants;
};

struct AnalysisResult {
  std::string spec_path;
  ProposedGains gains;
  double talpha = 0, rho = 0;
  UncertaintySet uncertainty;
  long budget = 0;
  unsigned seed = 0;
  LemmaConstants lemma;
  InitialState start;
  std::vector<TbetaAnalysis> runs;
  double seconds = 0;  // wall time of the sampled bounds
  bool certify = true;         // upper bounds were computed
  double tol = 0.01;           // relative gap the branch and bound aimed at
  double certify_seconds = 0;  // wall time of the certification
  // The bounds at the nominal point and what would change them (nominal.hpp), when a caller
  // computed them (analyze, check, report, synth do when the result is not certified).
  std::shared_ptr<const NominalCheck> nominal;
  std::vector<std::string> controllers;  // the run's: the nearest fix cites their results only
};

/// The analysis of `in` (run_inputs(spec) for a spec's own; model/run_inputs.hpp): its robot,
/// uncertainty set and gains, which a study changes in its copy of the RunInputs (a synthesis
/// candidate's gains, the nominal point's set, the robot without its armature), and its
/// trajectory, sampling, analysis settings, initial state, controllers and path.
/// Throws InputError for gamma <= 0, Delta < 0, T_beta not a positive multiple of T_alpha,
/// a payload range outside 0 <= min <= max, a budget below 100, and (from compute_lemma)
/// A not Hurwitz or kappa outside (0, decay rate).
AnalysisResult run_analysis(const RunInputs& in, const AnalysisOptions& options);

struct CheckOutcome {
  bool certified = false;                 // every analysed T_beta has a result certified by upper bounds
  std::vector<std::string> certified_by;  // "T_beta = 10 ms: Corollary 1 (48), split"
  std::vector<Result> certified_results;  // the result of each line of certified_by
  std::string nearest_fix;                // when not certified
  bool proven = false;                    // from proven upper bounds; false: sampled only (not proven)
  bool sampled_pass = false;              // the same test with the sampled lower bounds passes
  std::string plausible;                  // when not certified: what the sampled bounds say
};
CheckOutcome check_outcome(const AnalysisResult& result);

}  // namespace cdcsynth
