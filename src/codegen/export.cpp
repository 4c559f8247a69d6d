// The C generator of `cdcsynth export` (issue 14): cdc_controller.h and cdc_controller.c
// for the proposed controller of Theorem 1 (29)-(32) or Theorem 2 (29)-(31), (53)-(55),
// with the sampled sliding vector (74)-(75), the feedforward (30)-(31) held every T_beta
// from a const table computed here, and the desired trajectory evaluated in closed form.
// The generated code is straight-line (n is known): no loops over joints, no heap, no
// recursion, and libm's sqrt only for Theorem 1's ||s||.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "c_emitter.hpp"
#include "cdcsynth/codegen/export.hpp"
#include "cdcsynth/control/trajectory.hpp"
#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/model/units.hpp"
#include "export_internal.hpp"

namespace cdcsynth {
namespace codegen {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string idx(const char* name, int i) { return std::string(name) + "[" + std::to_string(i) + "]"; }
std::string var(const char* name, int i) { return std::string(name) + std::to_string(i); }

std::string array_init(const CEmitter& em, const VecN& v) {
  std::string s = "{";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + em.lit(v[i]);
  return s + "}";
}

// The T_beta samples of (30)-(31): per row tau_ff (n), the upper triangle of D^_d
// (n(n+1)/2, D^ is symmetric), and for the cycloidal profile cos and sin of its phase.
struct Table {
  std::vector<std::vector<double>> rows;
  int width = 0;
};

Table feedforward_table(const RunInputs& run, const Trajectory& traj, const TickPeriod& beta, bool phase) {
  const int n = run.dof();
  const Model model = build_model(*run.robot);
  Data data(n);
  const double T = traj.duration(), talpha = run.sampling.talpha;
  const long last = static_cast<long>(std::ceil(T / beta.seconds - 1e-9));  // t_J >= T: at rest after
  Table tab;
  tab.width = n + n * (n + 1) / 2 + (phase ? 2 : 0);
  for (long j = 0; j <= last; ++j) {
    const TrajectoryPoint d = traj.at(j * beta.seconds);  // as the built-in controller samples it
    std::vector<double> row;
    const VecN tau = rnea(model, data, d.q, d.qd, d.qdd);  // (30)
    for (int i = 0; i < n; ++i) row.push_back(tau[i]);
    const MatN D = mass_matrix(model, data, d.q);  // (31)
    for (int r = 0; r < n; ++r)
      for (int c = r; c < n; ++c) row.push_back(D(r, c));
    if (phase) {  // the phase at the latch tick k = j T_beta / T_alpha, as trajectory.cpp computes it
      const double u = std::min(std::max((j * beta.ticks) * talpha / T, 0.0), 1.0);
      double sn, cs;
      ::sincos(2 * kPi * u, &sn, &cs);
      row.push_back(cs);
      row.push_back(sn);
    }
    tab.rows.push_back(row);
  }
  return tab;
}

// Index of D^_d(r, c) in a table row (upper triangle, row-major), after the n torques.
int tri_index(int n, int r, int c) {
  if (r > c) std::swap(r, c);
  return n + r * n - r * (r - 1) / 2 + (c - r);
}

// The one Q format of --scalar fixed: enough integer bits for twice the largest magnitude the
// code holds - its constants (gains, trajectory, every table entry), the saturation factor's
// bound k_s + k_o / Delta and the joints' torque limits - the rest fractional.
void choose_q_format(const RunInputs& run, const Table& tab, GeneratedExport& g) {
  const ProposedGains& k = run.gains;
  double largest = 0;
  std::string what;
  const auto see = [&](double v, const std::string& name) {
    if (std::isfinite(v) && std::fabs(v) > largest) largest = std::fabs(v), what = name;
  };
  for (int i = 0; i < k.kv.size(); ++i) see(k.kv[i], "K_v"), see(k.kp[i], "K_p");
  see(k.ks, "k_s"), see(k.ko, "k_o");
  if (k.delta > 0) see(k.ks + k.ko / k.delta, "k_s + k_o / Delta, the saturation factor's bound");
  for (int i = 0; i < run.trajectory.q_init.size(); ++i)
    see(run.trajectory.q_init[i], "q_init"), see(run.trajectory.q_final[i], "q_final");
  for (const auto& row : tab.rows)
    for (double v : row) see(v, "a feedforward table entry");
  for (double v : run.robot->torque_limit) see(v, "a torque limit");
  see(30, "the quintic's coefficient 30");
  const int int_bits = std::max(1, static_cast<int>(std::ceil(std::log2(2 * largest))));
  if (int_bits > 24)
    throw InputError("--scalar", "fixed: the largest magnitude, " + std::to_string(largest) + " (" + what +
                     "), leaves fewer than 7 fractional bits in int32_t; export float");
  g.frac_bits = 31 - int_bits;
  g.q_largest = largest;
  g.q_largest_what = what;
}

}  // namespace

GeneratedExport generate(const RunInputs& run, const ExportOptions& o) {
  const ControllerInfo& info = controller_info(o.controller);
  if (info.ctm)
    throw InputError("--controller", o.controller + " is not a proposed controller; export theorem1 or theorem2");
  if (info.combined && !o.online)
    throw InputError("--controller", o.controller + " evaluates the model at the measurement every tick "
                     "((46)-(47), (67)-(68)), which a table of T_beta samples cannot hold: export it with "
                     "--feedforward online, or export theorem1 or theorem2");
  const bool combined = info.combined;
  if (run.trajectory.type == "csv")
    throw InputError(run.spec_path, 0, "trajectory.type", "export evaluates q_d(t) in C in closed form: "
                     "cycloidal and quintic are supported, a CSV trajectory is not");
  const bool theorem1 = !info.infinity_norm;
  const bool cycloidal = run.trajectory.type != "quintic";
  const int n = run.dof();
  const double talpha = run.sampling.talpha;
  const double tbeta = o.tbeta ? *o.tbeta : run.sampling.tbeta.front();
  const TickPeriod beta = tick_period(tbeta, talpha, "--tbeta");
  const auto traj = make_trajectory(run.trajectory, n);
  const double T = traj->duration();
  const ProposedGains& k = run.gains;

  GeneratedExport g;
  g.dof = n;
  g.talpha = talpha;
  g.tbeta = beta.seconds;
  g.ticks_per_latch = beta.ticks;
  if (o.online && o.scalar == ExportScalar::Fixed)
    throw InputError("--feedforward", "online needs sin and cos of the joint angles: export double or float");
  const Table tab = o.online ? Table() : feedforward_table(run, *traj, beta, cycloidal);
  g.table_rows = static_cast<long>(tab.rows.size());
  g.table_bytes = g.table_rows * tab.width * (o.scalar == ExportScalar::Double ? 8 : 4);
  if (o.scalar == ExportScalar::Fixed) choose_q_format(run, tab, g);
  const long traj_ticks = tick_period(T, talpha, "trajectory.duration").ticks;

  CEmitter em(o.scalar, g.frac_bits);
  std::ostringstream c;
  c << "/* cdc_controller.c: generated by `cdcsynth export` from " << run.spec_path
    << "; do not edit, regenerate. See README.md. */\n"
    << "#include \"cdc_controller.h\"\n";
  if (o.online)
    c << "#include <math.h> /* " << (theorem1 ? "sqrt: ||s|| of (32); " : "") << "sin, cos: the latch's q_d(t_j) */\n";
  else if (theorem1 && !em.fixed())
    c << "#include <math.h> /* sqrt only: ||s|| of (32) */\n";
  c << "\n#if defined(__AVR__)\n#include <avr/pgmspace.h> /* the table stays in flash */\n"
    << "#define CDC_ROM PROGMEM\n#define CDC_ROM_READ(p) "
    << (em.fixed() ? "((cdc_real)pgm_read_dword(p))" : "pgm_read_float(p)") << "\n#else\n"
    << "#define CDC_ROM\n#define CDC_ROM_READ(p) (*(p))\n#endif\n\n";
  if (em.fixed()) c << em.fixed_helpers(theorem1);
  // Gains and periods, each with its unit and equation.
  VecN kp_talpha = talpha * k.kp;  // as SlidingSurface forms K~_p
  c << "static const cdc_real CDC_KV[CDC_N] = " << array_init(em, k.kv) << ";  /* K_v of (4), (75), (32): 1/s */\n"
    << "static const cdc_real CDC_KP[CDC_N] = " << array_init(em, k.kp) << ";  /* K_p of (4), (32): 1/s^2 */\n"
    << "static const cdc_real CDC_KP_TALPHA[CDC_N] = " << array_init(em, kp_talpha)
    << ";  /* K~_p = T_alpha K_p of (74): 1/s */\n"
    << "static const cdc_real CDC_KS = " << em.lit(k.ks) << ";  /* k_s of " << (theorem1 ? "(32)" : "(55)") << ": 1/s */\n"
    << "static const cdc_real CDC_KO = " << em.lit(k.ko) << ";  /* k_o of " << (theorem1 ? "(32)" : "(55)")
    << ": rad/s^2 */\n"
    << "static const cdc_real CDC_DELTA = " << em.lit(k.delta) << ";  /* Delta, the boundary layer of "
    << (theorem1 ? "(32)" : "(54)") << ": rad/s */\n"
    << "#define CDC_TRAJ_TICKS " << traj_ticks << "L  /* the trajectory's duration T / T_alpha */\n";
  // The desired trajectory, (4)'s q_d: the spec's profile in closed form.
  const TrajectoryPoint end = traj->at(T);
  const VecN dq = run.trajectory.q_final - run.trajectory.q_init;
  c << "static const cdc_real CDC_QI[CDC_N] = " << array_init(em, run.trajectory.q_init) << ";  /* q_d(0): rad */\n"
    << "static const cdc_real CDC_DQ[CDC_N] = " << array_init(em, dq) << ";  /* q_final - q_init: rad */\n"
    << "static const cdc_real CDC_QEND[CDC_N] = " << array_init(em, end.q) << ";  /* q_d(t >= T): rad */\n"
    << "static const cdc_real CDC_INV_T = " << em.lit(1.0 / T) << ";  /* 1/T: 1/s */\n";
  if (cycloidal)
    c << "static const cdc_real CDC_INV_2PI = " << em.lit(1.0 / (2 * kPi)) << ";  /* 1/(2 pi) */\n"
      << "static const cdc_real CDC_ROT_C = " << em.lit(std::cos(2 * kPi * talpha / T))
      << ";  /* cos(2 pi T_alpha / T): the phase's step per tick */\n"
      << "static const cdc_real CDC_ROT_S = " << em.lit(std::sin(2 * kPi * talpha / T)) << ";  /* sin of the same */\n";
  if (!o.online) {
  // The table.
    c << "\n/* (30)-(31) at t_j = j T_beta, j = 0.." << g.table_rows - 1 << ", computed by cdcsynth's RNEA and CRBA\n"
      << " * on the spec's model (no payload). Per row: tau_ff (N m, " << n << "), the upper triangle of D^_d\n"
      << " * (kg m^2, " << n * (n + 1) / 2 << ", row by row)" << (cycloidal ? ", cos and sin of the phase at t_j" : "")
      << ". " << g.table_bytes << " bytes. */\n"
      << "static const cdc_real CDC_TABLE[CDC_SAMPLES][" << tab.width << "] CDC_ROM = {\n";
    for (const auto& row : tab.rows) {
      c << "  {";
      for (size_t i = 0; i < row.size(); ++i) c << (i ? ", " : "") << em.lit(row[i]);
      c << "},\n";
    }
    c << "};\n\n";
  }

  // cdc_init
  c << "void cdc_init(cdc_state *st) {\n  int i" << (combined ? "" : ", j") << ";\n  st->tick = 0;\n"
    << "  for (i = 0; i < CDC_N; ++i) {\n    st->integral[i] = " << em.lit(0) << ";  /* int(0) = 0, (74) */\n";
  if (combined)
    c << "    st->qdd_d[i] = " << em.lit(0) << ";\n  }\n";
  else
    c << "    st->tau_ff[i] = " << em.lit(0) << ";\n    for (j = 0; j < CDC_N; ++j) st->D_d[i][j] = " << em.lit(0)
      << ";\n  }\n";
  if (cycloidal) c << "  st->phase_c = " << em.lit(1) << ";\n  st->phase_s = " << em.lit(0) << ";\n";
  c << "}\n\n";

  GeneratedDynamics dyn;
  if (o.online) {
    dyn = generate_dynamics(*run.robot, o.scalar);
    emit_online_latch(em, c, run, T, traj_ticks, cycloidal, combined, g.costs.latch);
    g.costs.rnea = dyn.rnea;
    g.costs.crba = dyn.crba;
    g.costs.latch_sin_cos = cycloidal ? 2 : 0;
    if (!combined) {  // the combined forms run the model at the measurement instead, every tick
      g.costs.latch += dyn.rnea;
      g.costs.latch += dyn.crba;
      g.costs.latch_sin_cos += dyn.rnea_sin_cos + dyn.crba_sin_cos;
    }
  } else {
    // cdc_latch: a table row copied (no arithmetic); the phase re-seeded.
    em.count_into(&g.costs.latch);
    c << "void cdc_latch(cdc_state *st, long j) {\n  const cdc_real *row;\n"
      << "  if (j > CDC_SAMPLES - 1) j = CDC_SAMPLES - 1;  /* after T the trajectory holds still */\n"
      << "  row = CDC_TABLE[j];\n";
    for (int i = 0; i < n; ++i) c << "  st->tau_ff[" << i << "] = CDC_ROM_READ(row + " << i << ");" << (i == 0 ? "  /* (30) */" : "") << "\n";
    for (int r = 0; r < n; ++r)
      for (int cc = 0; cc < n; ++cc)
        c << "  st->D_d[" << r << "][" << cc << "] = CDC_ROM_READ(row + " << tri_index(n, r, cc) << ");"
          << (r == 0 && cc == 0 ? "  /* (31) */" : "") << "\n";
    if (cycloidal)
      c << "  st->phase_c = CDC_ROM_READ(row + " << tab.width - 2 << ");\n"
        << "  st->phase_s = CDC_ROM_READ(row + " << tab.width - 1 << ");\n";
    c << "}\n\n";
  }

  // cdc_step
  c << "void cdc_step(cdc_state *st, const cdc_real q[CDC_N], const cdc_real qd[CDC_N], cdc_real tau[CDC_N]) {\n"
    << "  const long k = st->tick;\n";
  for (int i = 0; i < n; ++i) c << "  cdc_real " << var("qdes", i) << ", " << var("qddes", i) << ";\n";
  c << "  if (k % CDC_TICKS_PER_LATCH == 0) cdc_latch(st, k / CDC_TICKS_PER_LATCH);  /* T_beta event */\n";
  em.count_into(&g.costs.desired);
  // After the trajectory's end both profiles hold q_d at its end point, at rest.
  auto hold_at_end = [&] {
    for (int i = 0; i < n; ++i)
      c << "      " << var("qdes", i) << " = " << idx("CDC_QEND", i) << ";\n      " << var("qddes", i)
        << " = " << em.lit(0) << ";\n";
  };
  c << "  {\n    /* q_d(t_k), q'_d(t_k): " << run.trajectory.type << " profile, rad and rad/s */\n";
  if (cycloidal) {
    c << "    const cdc_real pc = st->phase_c, ps = st->phase_s;\n"
      << "    if (k >= CDC_TRAJ_TICKS) {\n";
    hold_at_end();
    c << "    } else {\n      /* q_d = q_i + dq (t/T - sin(2 pi t/T)/(2 pi)), q'_d = dq (1 - cos(2 pi t/T))/T */\n"
      << "      const cdc_real u = " << em.tick_fraction("k", "CDC_TRAJ_TICKS", 1.0 / traj_ticks)
      << ";  /* t_k / T */\n"
      << "      const cdc_real prof = " << em.sub("u", em.mul("ps", "CDC_INV_2PI")) << ";\n"
      << "      const cdc_real rate = " << em.mul(CEmitter::par(em.sub(em.lit(1), "pc")), "CDC_INV_T") << ";\n";
    for (int i = 0; i < n; ++i)
      c << "      " << var("qdes", i) << " = " << em.add(idx("CDC_QI", i), em.mul("prof", idx("CDC_DQ", i)))
        << ";\n      " << var("qddes", i) << " = " << em.mul("rate", idx("CDC_DQ", i)) << ";\n";
    c << "    }\n    /* the phase of tick k + 1: one rotation by 2 pi T_alpha / T (re-seeded at every latch) */\n"
      << "    st->phase_c = " << em.sub(em.mul("pc", "CDC_ROT_C"), em.mul("ps", "CDC_ROT_S")) << ";\n"
      << "    st->phase_s = " << em.add(em.mul("ps", "CDC_ROT_C"), em.mul("pc", "CDC_ROT_S")) << ";\n";
  } else {
    c << "    if (k >= CDC_TRAJ_TICKS) {\n";
    hold_at_end();
    c << "    } else {\n      /* q_d = q_i + dq u^3 (10 - 15 u + 6 u^2), q'_d = dq 30 u^2 (1 - u)^2 / T, u = t/T */\n"
      << "      const cdc_real u = " << em.tick_fraction("k", "CDC_TRAJ_TICKS", 1.0 / traj_ticks)
      << ";  /* t_k / T */\n"
      << "      const cdc_real u2 = " << em.mul("u", "u") << ";\n"
      << "      const cdc_real w = " << em.sub(em.lit(1), "u") << ";\n"
      << "      const cdc_real prof = "
      << em.mul(em.mul("u2", "u"),
                CEmitter::par(em.add(em.lit(10), em.mul("u", CEmitter::par(em.add(em.lit(-15), em.mul(em.lit(6), "u")))))))
      << ";\n      const cdc_real rate = " << em.mul(em.mul(em.mul(em.lit(30), "u2"), em.mul("w", "w")), "CDC_INV_T")
      << ";\n";
    for (int i = 0; i < n; ++i)
      c << "      " << var("qdes", i) << " = " << em.add(idx("CDC_QI", i), em.mul("prof", idx("CDC_DQ", i)))
        << ";\n      " << var("qddes", i) << " = " << em.mul("rate", idx("CDC_DQ", i)) << ";\n";
    c << "    }\n";
  }
  c << "  }\n";
  g.costs.feedback.reserve(8);  // count_into keeps a pointer into it
  const auto line = [&](const std::string& what) {
    g.costs.feedback.push_back({what, {}});
    em.count_into(&g.costs.feedback.back().ops);
  };
  line("e = q - q_d, e' = q' - q'_d");
  c << "  {\n";
  for (int i = 0; i < n; ++i) {
    c << "    const cdc_real " << var("e", i) << " = " << em.sub(idx("q", i), var("qdes", i)) << ";"
      << (i == 0 ? "  /* e = q - q_d, rad */" : "") << "\n"
      << "    const cdc_real " << var("ed", i) << " = " << em.sub(idx("qd", i), var("qddes", i)) << ";"
      << (i == 0 ? "  /* e' = q' - q'_d, rad/s */" : "") << "\n";
  }
  line("(74) int(k) = int(k-1) + T_alpha K_p e (k >= 1)");
  for (int i = 0; i < n; ++i) {
    const std::string in = idx("st->integral", i);
    c << "    if (k > 0) " << in << " = " << em.add(in, em.mul(idx("CDC_KP_TALPHA", i), var("e", i)))
      << ";" << (i == 0 ? "  /* (74) */" : "") << "\n";
  }
  line("(75) s = e' + K_v e + int(k)");
  for (int i = 0; i < n; ++i) {
    const std::string in = idx("st->integral", i);
    c << "    const cdc_real " << var("s", i) << " = "
      << em.add(em.add(var("ed", i), em.mul(idx("CDC_KV", i), var("e", i))), in)
      << ";" << (i == 0 ? "  /* (75), rad/s */" : "") << "\n";
  }
  // v = -u_c: (32) or (53)-(55) with the sign folded into (29)'s subtraction.
  if (theorem1) {
    line("(32) g = k_s + k_o / (||s|| + Delta)");
    std::string sq = em.mul("s0", "s0");
    for (int i = 1; i < n; ++i) sq = em.add(sq, em.mul(var("s", i), var("s", i)));
    c << "    /* (32): u_c = -K_v e' - K_p e - (k_s + k_o / (||s|| + Delta)) s */\n"
      << "    const cdc_real den = " << em.add(em.sqrt(sq), "CDC_DELTA") << ";\n"
      << "    const cdc_real gain = " << em.add("CDC_KS", CEmitter::par("den > " + em.lit(0) + " ? " + em.div("CDC_KO", "den")
                                                                          + " : " + em.lit(0)))
      << ";  /* 1/s */\n";
    line("(32) -u_c = K_v e' + K_p e + g s");
    for (int i = 0; i < n; ++i)
      c << "    const cdc_real " << var("v", i) << " = "
        << em.add(em.add(em.mul(idx("CDC_KV", i), var("ed", i)), em.mul(idx("CDC_KP", i), var("e", i))),
                  em.mul("gain", var("s", i)))
        << ";" << (i == 0 ? "  /* -u_c, rad/s^2 */" : "") << "\n";
  } else {
    c << "    /* (53)-(55): u_c,i = -k_v,i e'_i - k_p,i e_i - (k_s + k_o / (|s_i| + Delta)) s_i */\n";
    line("(54) g_i = k_s + k_o / (|s_i| + Delta)");
    for (int i = 0; i < n; ++i) {
      const std::string s = var("s", i), den = var("den", i);
      c << "    const cdc_real " << den << " = " << em.add(CEmitter::par(s + " < " + em.lit(0) + " ? -" + s + " : " + s),
                                                       "CDC_DELTA")
        << ";  /* |s_i| + Delta of (54) */\n"
        << "    const cdc_real " << var("g", i) << " = "
        << em.add("CDC_KS", CEmitter::par(den + " > " + em.lit(0) + " ? " + em.div("CDC_KO", den) + " : " + em.lit(0)))
        << ";  /* 1/s */\n";
    }
    line("(55) -u_c,i = k_v,i e'_i + k_p,i e_i + g_i s_i");
    for (int i = 0; i < n; ++i)
      c << "    const cdc_real " << var("v", i) << " = "
        << em.add(em.add(em.mul(idx("CDC_KV", i), var("ed", i)), em.mul(idx("CDC_KP", i), var("e", i))),
                  em.mul(var("g", i), var("s", i)))
        << ";" << (i == 0 ? "  /* -u_c,i, rad/s^2 */" : "") << "\n";
  }
  if (combined) {
    const std::string eq = theorem1 ? "(46)-(47)" : "(67)-(68)";
    line(eq + " tau = D^(q) (q''_d + u_c) + h^(q, q'), the generated RNEA at the measurement");
    c << "    /* " << eq << ": tau = D^(q) (q''_d + u_c) + h^(q, q'), N m: the model at the measurement */\n"
      << "    cdc_real acc[CDC_N];\n";
    for (int i = 0; i < n; ++i) c << "    acc[" << i << "] = " << em.sub(idx("st->qdd_d", i), var("v", i)) << ";\n";
    c << "    cdc_rnea(q, qd, acc, tau);\n";
    g.costs.feedback.back().ops += dyn.rnea;
  } else {
    line("(29)-(31) tau = tau_ff + D^_d u_c");
    c << "    /* (29)-(31): tau = tau_ff + D^_d u_c, N m */\n";
    for (int r = 0; r < n; ++r) {
      std::string t = idx("st->tau_ff", r);
      for (int j = 0; j < n; ++j)
        t = em.sub(t, em.mul("st->D_d[" + std::to_string(r) + "][" + std::to_string(j) + "]", var("v", j)));
      c << "    tau[" << r << "] = " << t << ";\n";
    }
  }
  c << "  }\n  st->tick = k + 1;\n}\n";

  g.files.push_back({"cdc_controller.h", header_text(run, o, g, cycloidal)});
  g.files.push_back({"cdc_controller.c", c.str()});
  if (o.online) g.files.push_back({"cdc_dynamics.c", dyn.c_text});
  g.files.push_back({"README.md", readme_text(run, o, g, theorem1, cycloidal)});
  return g;
}

}  // namespace codegen

GeneratedExport generate_export(const RunInputs& run, const ExportOptions& options) {
  return codegen::generate(run, options);
}

}  // namespace cdcsynth
