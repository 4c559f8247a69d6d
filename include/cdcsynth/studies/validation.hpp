#pragma once
// Validation of the analysis by simulation: the proposed controllers at the corners of the
// uncertainty set and at seeded random points of it (parameter errors and payload), each
// compared with what the lemma variants claim.
//
// Two kinds of claim are checked per controller and lemma variant (paper, tight, split):
//  * the theorem's claim: ||s|| <= gamma (2-norm for theorem1, inf-norm for theorem2) and
//    x(t) in the variant's neighbourhood of radius ~gamma. It holds only when the gain
//    condition (39)/(60) holds, which is the verdict of `cdcsynth check`, not of this
//    command: a violation is reported loudly, its certification status comes from check.
//  * the lemma's implication: x(t) within the neighbourhood scaled by the sup of ||s|| seen
//    so far. This needs no gain condition (the bounds are linear in gamma), so it must
//    hold on every run; a violation beyond the sampling tolerance means a lemma constant
//    was underestimated, and makes the command exit 1.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/analysis/lemma.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/sim/simulation.hpp"

namespace cdcsynth {

struct ValidationOptions {
  std::vector<std::string> controllers;  // empty: the spec's proposed ones (theorem1, theorem2)
  std::vector<double> tbetas;            // empty: the spec's
  int samples = 200;                     // random points besides the corners
  unsigned seed = 1;
  int max_corners = 256;                 // more corners than this: a seeded random subset
  double lemma_tolerance = 0.02;         // relative slack for sampling (s seen at ticks only)
  bool use_analysis = true;              // run the analysis to know which claims are certified
  std::optional<long> analysis_budget;   // evaluations per bound (unset: the spec's)
  bool saturate = true;                  // torques clipped to the limits (SimulationCase)
  int threads = 2;                       // simulations (and bounds) computed at once
  /// Called after each simulated run (from any worker thread: must be thread-safe) with the
  /// runs finished so far and the total; unset: no progress.
  std::function<void(long done, long total)> progress;
};

/// The worst case of one ratio over all points and ticks, and where it happened.
struct Worst {
  double ratio = 0;
  double t = 0;         // s
  PlantPoint point;     // relative errors and payload
  bool diverged = false;
  void offer(double r, double time, const PlantPoint& p);
};

struct VariantCheck {
  LemmaVariant variant;
  Worst theorem;   // ratio(e, e') against the neighbourhood of radius ~gamma
  Worst lemma;     // ratio(e, e') / sup ||s|| so far, against the gamma = 1 neighbourhood
  bool lemma_violated = false;
  // From `run_analysis`: the result that certifies this controller's claim for this
  // variant at this T_beta (Theorem 1 / Corollary 1 for theorem1, Theorem 2 / Corollary 2
  // for theorem2; the combined forms are never certified), empty when none does.
  std::string certified_by;
  bool certified_violated = false;  // certified, and the run broke ||s|| <= gamma or x's claim
};

struct ControllerCheck {
  std::string controller;
  std::optional<double> tbeta_s;
  bool infinity_norm = false;  // theorem2: ||s||_inf and the box Z of (59)
  Worst s;                     // max ||s|| / gamma
  std::vector<VariantCheck> variants;
  int runs = 0, diverged = 0;
};

struct ValidationReport {
  LemmaConstants lemma;
  double gamma = 0;
  int corners = 0, random_points = 0;
  bool corners_sampled = false;  // true when the corners were a random subset
  std::vector<ControllerCheck> checks;
  bool lemma_implication_violated = false;  // a lemma implication was observed violated
  bool theorem_claim_violated = false;
  bool analysis_ran = false;
  bool certified_claim_violated = false;  // a claim the analysis certified was violated
  /// Exit code of `simulate --validate`: 1 when a certified claim or a lemma implication
  /// was violated (a bound was underestimated), 0 otherwise.
  int exit_code() const { return certified_claim_violated || lemma_implication_violated ? 1 : 0; }
};

ValidationReport validate(const Spec& spec, const ValidationOptions& options);

/// The points of the uncertainty set the validation runs: corners first, then random.
std::vector<PlantPoint> validation_points(const UncertaintySet& set, const ValidationOptions& o,
                                          int* corners, bool* sampled);

}  // namespace cdcsynth
