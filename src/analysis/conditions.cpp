#include "cdcsynth/analysis/conditions.hpp"

#include <cmath>
#include <sstream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/model/controller_kinds.hpp"

namespace cdcsynth {
namespace {

std::string num(double v) { return format_number(v, 4); }

// The requirements at t0 of each theorem: ||s(t0)|| <= gamma and x(t0) in the neighbourhood.
// The tight and split neighbourhoods also need xi(t0) = [int e; e](t0) = 0: the integral is
// reset at t0, so e(t0) = 0 (otherwise the term A e^{A(t-t0)} xi(t0) enlarges them).
void initial_requirements(GainCondition& c, bool infinity, double gamma, LemmaVariant variant,
                          const Neighbourhood& nb, const InitialState& st) {
  const double s_norm = infinity ? st.s.cwiseAbs().maxCoeff() : st.s.norm();
  const double ratio = nb.ratio(st.e, st.edot);
  const double e_norm = st.e.cwiseAbs().maxCoeff();
  const bool needs_on_trajectory = variant != LemmaVariant::Paper;
  c.initial_ok = s_norm <= gamma && ratio <= 1.0 && (!needs_on_trajectory || e_norm == 0.0);
  std::ostringstream o;
  o << (infinity ? "||s(t0)||_inf = " : "||s(t0)|| = ") << num(s_norm) << " rad/s "
    << (s_norm <= gamma ? "<= " : "> ") << "gamma; x(t0) at " << num(ratio)
    << " of the neighbourhood";
  if (needs_on_trajectory) o << "; e(t0) " << (e_norm == 0.0 ? "= 0" : "!= 0 (the " + std::string(to_string(variant)) + " bound needs e(t0) = 0)");
  c.initial_note = o.str();
}

}  // namespace

const std::array<ResultInfo, 4>& result_infos() {
  using B = BoundKind;
  using C = ControllerKind;
  static const std::array<ResultInfo, 4> infos{{
      {Result::Theorem1, "theorem1", "Theorem 1 (39)", "Theorem 1", false, true, C::Theorem1, B::N, B::M},
      {Result::Corollary1, "corollary1", "Corollary 1 (48)", "Corollary 1", false, false, C::Theorem1, B::N, B::M},
      {Result::Theorem2, "theorem2", "Theorem 2 (60)", "Theorem 2", true, true, C::Theorem2, B::N_inf, B::M_inf},
      {Result::Corollary2, "corollary2", "Corollary 2 (69)", "Corollary 2", true, false, C::Theorem2, B::N_inf, B::M_inf}}};
  return infos;
}

const ResultInfo& result_info(Result r) { return result_infos()[static_cast<size_t>(r)]; }

std::string result_keys(const char* separator) {
  std::string list;
  for (const ResultInfo& r : result_infos()) list += (list.empty() ? "" : separator) + std::string(r.key);
  return list;
}

Result parse_result(const std::string& key, const std::string& option) {
  for (const ResultInfo& r : result_infos())
    if (key == r.key) return r.result;
  throw InputError(option, "'" + key + "' is not one of " + result_keys());
}

bool certifies(Result r, const ControllerInfo& c) {
  return !c.ctm && c.infinity_norm == controller_info(result_info(r).controller).infinity_norm;
}

bool result_in_family(Result r, const std::vector<std::string>& controllers) {
  bool any = false, match = false;
  for (const std::string& name : controllers) {
    const ControllerInfo& c = controller_info(name, "controllers");
    if (c.ctm) continue;
    any = true;
    match = match || certifies(r, c);
  }
  return !any || match;
}

std::array<GainCondition, 4> gain_conditions(double N, double M, double N_inf, double M_inf,
                                             bool N_vacuous, const ProposedGains& g, double rho,
                                             LemmaVariant variant, const Neighbourhood& ball,
                                             const Neighbourhood& box, const InitialState& start) {
  std::array<GainCondition, 4> out;
  const double layer = 1.0 + g.delta / g.gamma;  // (1 + Delta/gamma)
  auto theorem = [&](GainCondition& c, double n, double m) {  // (39), (60)
    c.lower = n * layer;
    if (m > 0) c.upper = (g.ks - rho) * (g.delta + g.gamma) / m;
    c.feasible = g.ks > rho && (!c.upper || c.lower < *c.upper);
    if (!c.feasible)
      c.empty_because = g.ks <= rho ? "k_s <= rho"
                                    : "lower side N(1+Delta/gamma) = " + num(c.lower) + " rad/s^2 >= upper side (k_s-rho)(Delta+gamma)/M = " + num(*c.upper) + " rad/s^2";
    c.contains_ko = c.feasible && g.ko > c.lower && (!c.upper || g.ko < *c.upper);
  };
  auto corollary = [&](GainCondition& c, double n, double m) {  // (48), (69)
    c.feasible = m < 1.0;
    c.lower = c.feasible ? n * layer / (1.0 - m) : INFINITY;
    if (!c.feasible) c.empty_because = "needs M < 1, M = " + num(m);
    c.contains_ko = c.feasible && g.ko > c.lower;
  };
  for (int i = 0; i < 4; ++i) {
    const ResultInfo& r = result_info(i);
    out[i].result = r.result, out[i].key = r.key, out[i].label = r.label;
    const double n = r.infinity_norm ? N_inf : N, m = r.infinity_norm ? M_inf : M;
    if (r.theorem) theorem(out[i], n, m);
    else corollary(out[i], n, m);
  }
  for (int i = 0; i < 4; ++i) {
    const bool infinity = result_info(i).infinity_norm;
    initial_requirements(out[i], infinity, g.gamma, variant, infinity ? box : ball, start);
    out[i].vacuous = N_vacuous;
  }
  return out;
}

std::string verdict(const GainCondition& c, LemmaVariant variant, double ko, bool proven) {
  std::ostringstream o;
  o << c.label << ", " << to_string(variant) << ": ";
  const std::string no = proven ? "NOT certified" : "fails with the sampled bounds";
  const std::string range = "(" + num(c.lower) + ", " + (c.upper ? num(*c.upper) : "inf") + ") rad/s^2";
  if (!c.feasible) {
    o << no << ", no k_o works: " << c.empty_because;
  } else if (!c.contains_ko) {
    o << no << ": k_o = " << num(ko) << " rad/s^2 is outside " << range;
  } else if (!c.initial_ok) {
    o << no << ": k_o in " << range << " but the initial condition fails (" << c.initial_note << ")";
  } else {
    o << (proven ? "certified" : "holds with the sampled bounds (not proven)") << ": k_o = " << num(ko)
      << " rad/s^2 in " << range;
  }
  if (c.vacuous) o << " [vacuous: N is a maximum over every configuration and astronomically large velocities]";
  return o.str();
}

}  // namespace cdcsynth
