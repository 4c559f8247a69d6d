#include <cmath>
#include <cstdio>
#include <sstream>

#include "cdcsynth/model/units.hpp"
#include "cdcsynth/report/printouts.hpp"

namespace cdcsynth {
namespace {

std::string where(const Worst& w, const UncertaintySet& set) {
  std::ostringstream o;
  o.precision(4);
  o << "t = " << w.t << " s, payload " << w.point.payload << " kg";
  bool all_corner = !w.point.relative.empty();
  for (int k = 0; k < int(w.point.relative.size()); ++k)
    all_corner &= std::fabs(std::fabs(w.point.relative[k]) - set.parameters[k].bound) < 1e-15;
  if (all_corner) {
    o << ", corner ";
    for (double r : w.point.relative) o << (r > 0 ? '+' : '-');
  } else if (!w.point.relative.empty()) {
    o << ", relative errors [";
    for (size_t k = 0; k < w.point.relative.size(); ++k) o << (k ? ", " : "") << w.point.relative[k];
    o << "]";
  }
  return o.str();
}

std::string ratio(double r) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", r);
  return buf;
}

}  // namespace

std::string format_validation(const ValidationReport& r, const Spec& spec) {
  std::ostringstream o;
  const LemmaConstants& L = r.lemma;
  o << "cdcsynth simulate --validate " << spec.path << "\n"
    << "points of the uncertainty set: " << r.corners << (r.corners_sampled ? " random corners" : " corners")
    << " + " << r.random_points << " random points (parameter errors and payload "
    << spec.uncertainty.payload_min << ".." << spec.uncertainty.payload_max << " kg)\n"
    << "gamma = " << r.gamma << " rad/s; lemma constants: log10(epsilon) = " << L.log10_epsilon
    << ", epsilon_tight = " << L.epsilon_tight << ", L_e = " << L.L_e << ", L_edot = " << L.L_edot
    << " (inf-norm: " << L.epsilon_tight_inf << ", " << L.L_e_inf << ", " << L.L_edot_inf << ")\n\n"
    << "Theorem claims (||s|| <= gamma, x in the neighbourhood): they hold only if a gain\n"
    << "condition ((39), (48) for theorem1; (60), (69) for theorem2) holds. "
    << (r.analysis_ran ? "The analysis (as in `cdcsynth check`,\nwith its sampled bounds) says which are certified."
                       : "The analysis was not run:\nno claim counts as certified.")
    << " Ratios are observed / claimed (<= 1: claim held).\n"
    << "Lemma implications (x within the neighbourhood scaled by the sup of ||s|| so far) need no\n"
    << "gain condition: a ratio above 1 + " << 0.02 << " (sampling tolerance) means a lemma bound was\n"
    << "underestimated.\n\n";
  for (const ControllerCheck& c : r.checks) {
    o << c.controller << ", T_beta = " << format_duration(*c.tbeta_s) << " (" << c.runs << " runs"
      << (c.diverged ? ", " + std::to_string(c.diverged) + " DIVERGED" : "") << "), "
      << (c.infinity_norm ? "inf-norm" : "2-norm") << "\n";
    o << "  max ||s||/gamma      " << ratio(c.s.ratio) << "   at " << where(c.s, spec.uncertainty)
      << (c.s.ratio > 1 ? "   <-- VIOLATED" : "") << "\n";
    for (const VariantCheck& v : c.variants) {
      o << "  " << to_string(v.variant) << ": theorem x-claim " << ratio(v.theorem.ratio)
        << (v.theorem.ratio > 1 ? " VIOLATED" : " held") << ";  lemma implication "
        << ratio(v.lemma.ratio) << (v.lemma_violated ? " VIOLATED" : " held") << "   (worst at "
        << where(v.lemma, spec.uncertainty) << ")\n"
        << "      " << (v.certified_by.empty() ? "claim not certified by the analysis"
                                                : "claim certified by " + v.certified_by)
        << (v.certified_violated ? "  <-- CERTIFIED CLAIM VIOLATED: a bound was underestimated" : "")
        << "\n";
    }
    o << "\n";
  }
  if (r.theorem_claim_violated && !r.certified_claim_violated)
    o << "note: a theorem claim was violated on at least one run, but no violated claim was certified\n"
         "note: by the analysis (the gains do not satisfy the conditions): nothing was underestimated.\n";
  if (r.certified_claim_violated) {
    o << "ERROR: a claim the analysis CERTIFIED was violated: N, M or a lemma constant was\n"
         "ERROR: underestimated (the sampled bounds are lower bounds of the true maxima), or the\n"
         "ERROR: sampled loop broke the continuous-time theorem: " << sampling_flag(spec.gains, spec.sampling.talpha).message << "\n";
  }
  if (r.lemma_implication_violated)
    o << "ERROR: a lemma implication was violated: a lemma constant was underestimated.\n";
  o << (r.exit_code() ? "Exit 1.\n" : "No certified claim and no lemma implication was violated (exit 0).\n");
  return o.str();
}

}  // namespace cdcsynth
