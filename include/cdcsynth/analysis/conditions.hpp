#pragma once
// The gain conditions on k_o: Theorem 1 (39), Corollary 1 (48), Theorem 2 (60),
// Corollary 2 (69), each with its initial-condition requirements, for one lemma variant.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/analysis/bounds.hpp"
#include "cdcsynth/analysis/lemma.hpp"
#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/model/run_inputs.hpp"

namespace cdcsynth {

/// The start of the motion: e(t0), e'(t0) and s(t0) = e'(t0) + K_v e(t0) (integral reset;
/// run_analysis computes it from the spec's initial state and the run's gains).
struct InitialState {
  VecN e, edot, s;
};

/// The four results on k_o, in the order of every array of them (gain_conditions(),
/// VariantAnalysis::conditions), with what the other layers need to know of each: the one
/// place their keys, names and bounds are written.
enum class Result { Theorem1, Corollary1, Theorem2, Corollary2 };
struct ResultInfo {
  Result result;
  const char* key;      // "theorem1": JSON keys, --result
  const char* label;    // "Theorem 1 (39)"
  const char* name;     // "Theorem 1": the label without its equation number
  bool infinity_norm;   // (60), (69): N_inf, M_inf and the per-joint box; else N, M and the 2-norm set
  bool theorem;         // (39), (60): k_o has an upper side; else a corollary, k_o > lower only (needs M < 1)
  ControllerKind controller;  // the controller it certifies (and its combined form): Theorem1 | Theorem2
  BoundKind n_bound, m_bound;  // the bounds it reads: N, M (37)-(38) or N_inf, M_inf (57)-(58)
};
const std::array<ResultInfo, 4>& result_infos();
const ResultInfo& result_info(Result r);
inline const ResultInfo& result_info(int index) { return result_infos().at(static_cast<size_t>(index)); }
/// The result with this key; throws InputError naming `option` and listing the keys.
Result parse_result(const std::string& key, const std::string& option);
/// The keys of result_infos() in order, joined by `separator`: "theorem1, corollary1, ...".
std::string result_keys(const char* separator = ", ");
/// Whether result `r` certifies controller `c`: the same norm family (Theorem 1 (39) and
/// Corollary 1 (48) theorem1 and theorem1-combined, (60) and (69) the Theorem 2 ones).
bool certifies(Result r, const ControllerInfo& c);

/// Whether result `r` certifies one of `controllers` (a spec's list). True for every
/// result when the list has no proposed controller.
bool result_in_family(Result r, const std::vector<std::string>& controllers);

struct GainCondition {
  Result result = Result::Theorem1;
  std::string key;    // result_info(result).key: theorem1 | corollary1 | theorem2 | corollary2
  std::string label;  // result_info(result).label: "Theorem 1 (39)"
  double lower = 0;              // rad/s^2, k_o must exceed it
  std::optional<double> upper;   // rad/s^2, k_o must stay below it (none: unbounded)
  bool feasible = false;         // the interval is non-empty
  std::string empty_because;     // which side fails when it is empty
  bool contains_ko = false;
  bool initial_ok = false;
  std::string initial_note;      // what the initial-condition requirement needs and got
  bool vacuous = false;          // rests on a bound over a neighbourhood that covers everything
  bool certified() const { return feasible && contains_ko && initial_ok; }
};

/// N, M (2-norm) and N_inf, M_inf for one variant; `ball`, `box` its neighbourhoods.
std::array<GainCondition, 4> gain_conditions(double N, double M, double N_inf, double M_inf,
                                             bool N_vacuous, const ProposedGains& gains, double rho,
                                             LemmaVariant variant, const Neighbourhood& ball,
                                             const Neighbourhood& box, const InitialState& start);

/// "Corollary 1 (48), tight: certified: k_o = 10 rad/s^2 > 5.1 rad/s^2" and similar.
/// `proven` = false for conditions from the sampled lower bounds: "holds with the sampled
/// bounds" / "fails with the sampled bounds" instead of "certified" / "NOT certified".
std::string verdict(const GainCondition& c, LemmaVariant variant, double ko, bool proven = true);

}  // namespace cdcsynth
