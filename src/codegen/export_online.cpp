// --feedforward online: cdc_latch computes (30)-(31) itself at t_j = j T_beta - the desired
// q_d, q'_d, q''_d in closed form, then the generated robot-specialised RNEA (30) and CRBA
// (31) of cdc_dynamics.c - instead of reading a table row.
#include <cmath>

#include "export_internal.hpp"

namespace cdcsynth::codegen {
namespace {
constexpr double kPi = 3.14159265358979323846;
std::string idx(const char* name, int i) { return std::string(name) + "[" + std::to_string(i) + "]"; }
}  // namespace

void emit_online_latch(CEmitter& em, std::ostream& c, const RunInputs& run, double T, long traj_ticks, bool cycloidal,
                       bool combined, OpCount& ops) {
  const int n = run.dof();
  em.count_into(&ops);
  const bool flt = std::string(em.type()) == "float";
  c << "static const cdc_real CDC_INV_T2 = " << em.lit(1.0 / (T * T)) << ";  /* 1/T^2: 1/s^2 */\n";
  if (cycloidal) c << "static const cdc_real CDC_2PI = " << em.lit(2 * kPi) << ";  /* 2 pi */\n";
  c << "\n/* The T_beta event j, online: (30)-(31) at t_j = j T_beta from the generated dynamics. */\n"
    << "void cdc_latch(cdc_state *st, long j) {\n"
    << (combined ? "  cdc_real qdds[CDC_N];  /* q''_d at t_j: rad/s^2 (the combined forms hold only it) */\n"
                 : "  cdc_real qs[CDC_N], qds[CDC_N], qdds[CDC_N];  /* q_d, q'_d, q''_d at t_j: rad, rad/s, rad/s^2 */\n")
    << "  const long k = j * CDC_TICKS_PER_LATCH;\n  if (k >= CDC_TRAJ_TICKS) {  /* after T the trajectory holds still */\n";
  for (int i = 0; i < n; ++i) {
    if (!combined) c << "    qs[" << i << "] = " << idx("CDC_QEND", i) << ";\n    qds[" << i << "] = " << em.lit(0) << ";\n";
    c << "    qdds[" << i << "] = " << em.lit(0) << ";\n";
  }
  c << "  } else {\n    const cdc_real u = " << em.tick_fraction("k", "CDC_TRAJ_TICKS", 1.0 / traj_ticks) << ";  /* t_j / T */\n";
  std::string prof, rate, acc;
  if (cycloidal) {
    c << "    const cdc_real ph = " << em.mul("u", "CDC_2PI") << ";\n"
      << "    const cdc_real cph = " << (flt ? "cosf" : "cos") << "(ph), sph = " << (flt ? "sinf" : "sin") << "(ph);\n"
      << "    st->phase_c = cph;  /* re-seeds the per-tick rotation of cdc_step */\n    st->phase_s = sph;\n"
      << "    /* q_d = q_i + dq (u - sin/(2 pi)), q'_d = dq (1 - cos)/T, q''_d = dq 2 pi sin / T^2 */\n";
    if (!combined) {
      prof = em.sub("u", em.mul("sph", "CDC_INV_2PI"));
      rate = em.mul(CEmitter::par(em.sub(em.lit(1), "cph")), "CDC_INV_T");
    }
    acc = em.mul(em.mul("sph", "CDC_2PI"), "CDC_INV_T2");
  } else {
    if (!combined) {
      c << "    const cdc_real u2 = " << em.mul("u", "u") << ";\n    const cdc_real w = " << em.sub(em.lit(1), "u") << ";\n";
      prof = em.mul(em.mul("u2", "u"), CEmitter::par(em.add(em.lit(10), em.mul("u", CEmitter::par(em.add(
                                                                             em.lit(-15), em.mul(em.lit(6), "u")))))));
      rate = em.mul(em.mul(em.mul(em.lit(30), "u2"), em.mul("w", "w")), "CDC_INV_T");
    }
    acc = em.mul(em.mul(em.mul(em.lit(60), "u"),
                        CEmitter::par(em.add(em.lit(1), em.mul("u", CEmitter::par(em.add(em.lit(-3), em.mul(em.lit(2), "u"))))))),
                 "CDC_INV_T2");
  }
  if (!combined) c << "    const cdc_real prof = " << prof << ", rate = " << rate << ";\n";
  c << "    const cdc_real acc = " << acc << ";\n";
  for (int i = 0; i < n; ++i) {
    if (!combined)
      c << "    qs[" << i << "] = " << em.add(idx("CDC_QI", i), em.mul("prof", idx("CDC_DQ", i))) << ";\n    qds[" << i
        << "] = " << em.mul("rate", idx("CDC_DQ", i)) << ";\n";
    c << "    qdds[" << i << "] = " << em.mul("acc", idx("CDC_DQ", i)) << ";\n";
  }
  c << "  }\n";
  if (combined)
    for (int i = 0; i < n; ++i) c << "  st->qdd_d[" << i << "] = qdds[" << i << "];\n";
  else
    c << "  cdc_rnea(qs, qds, qdds, st->tau_ff);  /* (30) */\n  cdc_mass_matrix(qs, st->D_d);  /* (31) */\n";
  c << "}\n\n";
}

}  // namespace cdcsynth::codegen
