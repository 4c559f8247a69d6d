#pragma once
// The constants of Lemmas 1-2 for diagonal gains K_v, K_p: A of (7), ||A|| of (9), the
// pair (g, kappa) of (8), mu (18), alpha* (corrected, notes.md), T (19) and epsilon (17),
// plus the two rigorous refinements of notes.md ("tight": one ball of radius
// epsilon_tight*gamma, "split": separate bounds L_e*gamma on e and L_edot*gamma on e').
// Derivations: docs/analysis.md.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/model/robot.hpp"

namespace cdcsynth {

using MatX = Eigen::MatrixXd;

struct LemmaConstants {  // for K_v, K_p diagonal
  MatX A;                // (7), 2n x 2n
  double norm_A = 0;     // (9), spectral norm, 1/s
  double decay_rate = 0; // -max Re lambda(A), 1/s
  double kappa = 0;      // (8), 1/s, in (0, decay_rate)
  double g = 0;          // (8), sup_t ||e^{At}|| e^{kappa t}, dimensionless
  double mu = 0;         // (18) ||A|| / kappa
  double alpha_star = 0; // mu / (1 + mu) (corrected; the paper prints ||A||/(1+kappa/||A||))
  double T = 0;          // (19) -ln(alpha*/g)/kappa, s
  double log10_epsilon = 0;  // log10 of (17); epsilon itself overflows nothing but is ~1e17
  bool kappa_chosen = true;  // true: kappa minimises epsilon; false: fixed by the user

  // 2-norm refinements (notes.md): ||x - x_d|| <= epsilon_tight*gamma, ||e|| <= L_e*gamma,
  // ||e'|| <= L_edot*gamma while ||s|| <= gamma and xi(t0) = 0.
  double epsilon_tight = 0, L_e = 0, L_edot = 0;
  // Per-joint infinity-norm forms for Theorem 2 (||s||_inf <= gamma; diagonal gains, so the
  // joints decouple): |x_i - x_d,i| <= epsilon_tight_inf*gamma, |e_i| <= L_e_inf*gamma,
  // |e'_i| <= L_edot_inf*gamma (each the maximum over joints).
  double epsilon_tight_inf = 0, L_e_inf = 0, L_edot_inf = 0;
  VecN epsilon_tight_joint, L_e_joint, L_edot_joint;  // the per-joint values behind the *_inf
  double g_attained = 0;     // largest ||e^{At}||e^{kappa t} found; g is a certified upper bound
  double t_g = 0;            // s, where g_attained was found

  VecN kv, kp;  // the gains the constants belong to
};

/// The impulse-response integrals alone (epsilon_tight, L_e, L_edot and their per-joint and
/// inf forms; the other fields stay empty) at a chosen resolution, in steps per radian of
/// the fastest block still integrated (compute_lemma uses 2000). They are upper bounds at
/// every resolution (docs/analysis.md, "Lemma integrals"), tighter at finer ones. For tests.
LemmaConstants impulse_norm_bounds(const VecN& kv, const VecN& kp, double steps_per_radian);

/// Computes every constant. `kappa` unset: chosen in (0, decay_rate) to minimise epsilon.
/// Throws InputError when the gains are not positive (A not Hurwitz) or a given kappa lies
/// outside (0, decay_rate); the message states the allowed range.
LemmaConstants compute_lemma(const VecN& kv, const VecN& kp, std::optional<double> kappa = {});

/// A of (7) for diagonal gains.
MatX state_matrix(const VecN& kv, const VecN& kp);
/// g(kappa) = sup_{t>=0} ||e^{At}|| e^{kappa t} (8), with a search that covers the tail.
/// Also returns the t where the supremum is attained when `t_at` is non-null.
double growth_constant(const MatX& A, double kappa, double* t_at = nullptr);
/// log10 of epsilon (17) for given ||A||, kappa, g.
double log10_epsilon(double norm_A, double kappa, double g);

/// The neighbourhoods of x_d a bound is maximised over (notes.md), and what every layer needs
/// to know of each: the one list of lemma variants.
enum class LemmaVariant { Paper, Tight, Split };
struct LemmaVariantInfo {
  LemmaVariant variant;
  const char* key;    // "paper": JSON keys, --lemma, the sweep's columns, the printouts
  const char* label;  // "Lemma 2 as published (17)": what the neighbourhood is, in words
  /// false for the paper's Lemma 2: its epsilon (17) is so large that the neighbourhood holds
  /// every configuration (N vacuous, M a maximum over all of them), so the plots and the
  /// nominal what-ifs leave it out; tight and split are its rigorous replacements.
  bool rigorous;
};
const std::array<LemmaVariantInfo, 3>& lemma_variants();
const LemmaVariantInfo& variant_info(LemmaVariant v);
/// The variant with this key ("paper" | "tight" | "split"); throws InputError naming `option`
/// and listing the keys otherwise.
const LemmaVariantInfo& variant_info(const std::string& key, const std::string& option = "--lemma");
/// The keys of lemma_variants() in order; rigorous_only: without the paper's.
std::vector<const char*> lemma_variant_keys(bool rigorous_only = false);
/// Every variant of lemma_variants(), in order: what an analysis runs unless told otherwise.
std::vector<LemmaVariant> default_variants();
const char* to_string(LemmaVariant v);  // variant_info(v).key
/// variant_info(text).variant; throws InputError naming --lemma otherwise.
LemmaVariant parse_variant(const std::string& text);

/// The neighbourhood of x_d each variant certifies for ||s|| <= gamma: the 2-norm form for
/// Theorem 1 (a ball in R^2n, or the product of an e-ball and an e'-ball for "split"), the
/// infinity-norm box for Theorem 2 (Z of (59), per joint).
struct Neighbourhood {
  LemmaVariant variant = LemmaVariant::Tight;
  bool infinity_norm = false;
  bool joint_ball = false;     // true: one radius on [e; e'] together (paper, tight)
  double radius_state = 0;     // joint_ball: radius on [e; e'], rad and rad/s mixed as in (16)
  double radius_e = 0;         // split: rad
  double radius_edot = 0;      // split: rad/s
  VecN box_e, box_edot;        // infinity_norm: per-joint half-widths, rad and rad/s
  bool contains(const VecN& e, const VecN& edot) const;
  /// Largest ||.||/radius over the constraints: <= 1 inside, 1 on the boundary.
  double ratio(const VecN& e, const VecN& edot) const;
};

Neighbourhood neighbourhood(const LemmaConstants& lemma, LemmaVariant variant, bool infinity_norm,
                            double gamma);

}  // namespace cdcsynth
