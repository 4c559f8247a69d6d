// A second, independent implementation of the paper scenario, written from the
// definitions of issue 4 and docs/simulation.md (not from src/control or src/sim), and
// compared with `simulate` metric by metric. It shares nothing with the tool but the spec
// file's numbers: the plant is paper3dof's closed-form Lagrangian (point masses at the
// ends of links 2 and 3, the waist's own inertia about the vertical axis, zero angles =
// arm straight up), integrated by its own RK4; the controllers, the multi-rate schedule,
// the sliding vector (74)-(75) and the metrics are re-implemented here.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>

#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/sim/simulation.hpp"
#include "test_util.hpp"

using namespace cdcsynth;

namespace {

using V = Eigen::Vector3d;
using M = Eigen::Matrix3d;

// The arm of Section 4: waist inertia I1 (kg m^2), point masses m2 and m3 (m3 plus the
// payload) at the distal ends of links of length l2 and l3.
struct Arm {
  double I1, m2, m3, l2, l3, g = 9.81;

  M D(const V& q) const {
    const double s2 = std::sin(q[1]), s23 = std::sin(q[1] + q[2]), c3 = std::cos(q[2]);
    const double r2 = l2 * s2, r3 = l2 * s2 + l3 * s23;  // distances from the waist axis
    M d = M::Zero();
    d(0, 0) = I1 + m2 * r2 * r2 + m3 * r3 * r3;
    d(1, 1) = m2 * l2 * l2 + m3 * (l2 * l2 + l3 * l3 + 2 * l2 * l3 * c3);
    d(1, 2) = d(2, 1) = m3 * (l3 * l3 + l2 * l3 * c3);
    d(2, 2) = m3 * l3 * l3;
    return d;
  }
  // dD[k] = dD/dq_k, by hand.
  std::array<M, 3> dD(const V& q) const {
    const double s2 = std::sin(q[1]), c2 = std::cos(q[1]);
    const double s23 = std::sin(q[1] + q[2]), c23 = std::cos(q[1] + q[2]), s3 = std::sin(q[2]);
    const double r2 = l2 * s2, r3 = l2 * s2 + l3 * s23;
    std::array<M, 3> out{M::Zero(), M::Zero(), M::Zero()};
    out[1](0, 0) = 2 * m2 * r2 * l2 * c2 + 2 * m3 * r3 * (l2 * c2 + l3 * c23);
    out[2](0, 0) = 2 * m3 * r3 * l3 * c23;
    out[2](1, 1) = -2 * m3 * l2 * l3 * s3;
    out[2](1, 2) = out[2](2, 1) = -m3 * l2 * l3 * s3;
    return out;
  }
  // h = C(q, q') q' + g(q), C from the Christoffel symbols of D; V = g (m2 z2 + m3 z3).
  V h(const V& q, const V& qd) const {
    const auto d = dD(q);
    V out = V::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          out[i] += 0.5 * (d[k](i, j) + d[j](i, k) - d[i](j, k)) * qd[j] * qd[k];
    const double s2 = std::sin(q[1]), s23 = std::sin(q[1] + q[2]);
    out[1] += -g * (m2 * l2 * s2 + m3 * (l2 * s2 + l3 * s23));
    out[2] += -g * m3 * l3 * s23;
    return out;
  }
  V qdd(const V& q, const V& qd, const V& tau) const { return D(q).llt().solve(tau - h(q, qd)); }
};

struct Desired {
  V q, qd, qdd;
};

// The corrected cycloidal profile (notes.md): q_i + dq (t/T - sin(2 pi t/T)/(2 pi)).
Desired cycloid(const V& qi, const V& qf, double T, double t) {
  const double w = 2 * M_PI / T;
  const V dq = qf - qi;
  return {qi + dq * (t / T - std::sin(w * t) / (2 * M_PI)), dq * (1 - std::cos(w * t)) / T,
          dq * (w * std::sin(w * t) / T)};
}

struct IndependentRun {
  double theta_max_deg = 0, theta_rms_deg = 0, tau_max = 0, tau_rms = 0, s_max = 0,
         x_err_max = 0, tau_variation = 0;
};

// controller: "ctm" (paper timing), "theorem1" or "theorem2"; tbeta in ticks.
IndependentRun run(const Spec& spec, const std::string& controller, double payload, int tbeta_ticks) {
  const double f = spec.true_plant.relative.empty() ? 1.0 : 1.0 + spec.true_plant.relative[0];
  const Arm model{0.0213, 0.782, 0.782, 0.23, 0.23};
  const Arm truth{0.0213 * f, 0.782 * f, 0.782 * f + payload, 0.23 * f, 0.23 * f};
  const double Ta = spec.sampling.talpha;
  const int sub = spec.sampling.substeps;
  const long K = std::lround(spec.trajectory.duration / Ta);
  const V qi = spec.trajectory.q_init, qf = spec.trajectory.q_final;
  const double T = spec.trajectory.duration;
  const ProposedGains& G = spec.gains;
  const V kv = G.kv, kp = G.kp;
  const int tgamma_ticks = static_cast<int>(std::lround(spec.ctm.tgamma / Ta));

  V q = cycloid(qi, qf, T, 0).q, qd = cycloid(qi, qf, T, 0).qd;
  V integral = V::Zero();
  std::vector<V> q_hist, qd_hist;  // measurements, for CTM's delay
  V e_max = V::Zero(), e_sq = V::Zero(), t_max = V::Zero(), t_sq = V::Zero(), tau_prev = V::Zero();
  IndependentRun r;
  for (long k = 0; k <= K; ++k) {
    const double t = k * Ta;
    q_hist.push_back(q);
    qd_hist.push_back(qd);
    const Desired d = cycloid(qi, qf, T, t);
    const V e = q - d.q, ed = qd - d.qd;
    if (k > 0) integral += Ta * kp.cwiseProduct(e);  // (74)-(75), right endpoint
    const V s = ed + kv.cwiseProduct(e) + integral;
    V tau;
    if (controller == "ctm") {
      const long j = k / tgamma_ticks;
      const long src = std::max(0L, j - 1) * tgamma_ticks;
      const Desired ds = cycloid(qi, qf, T, src * Ta);
      const V es = q_hist[src] - ds.q, eds = qd_hist[src] - ds.qd;
      const V u = ds.qdd - spec.ctm.kv.cwiseProduct(eds) - spec.ctm.kp.cwiseProduct(es);
      tau = model.D(q_hist[src]) * u + model.h(q_hist[src], qd_hist[src]);
    } else {
      const Desired db = cycloid(qi, qf, T, (k / tbeta_ticks) * tbeta_ticks * Ta);  // held
      const M Dd = model.D(db.q);
      const V tff = Dd * db.qdd + model.h(db.q, db.qd);  // (30)
      V sat;
      if (controller == "theorem1")
        sat = s / (s.norm() + G.delta);  // (32)
      else
        for (int i = 0; i < 3; ++i) sat[i] = s[i] / (std::abs(s[i]) + G.delta);  // (55)
      const V u = -kv.cwiseProduct(ed) - kp.cwiseProduct(e) - G.ks * s - G.ko * sat;
      tau = tff + Dd * u;  // (29), (31)
    }
    // Metrics over k = 0..K of the measured error and the torque applied from t_k.
    e_max = e_max.cwiseMax(e.cwiseAbs());
    e_sq += e.cwiseAbs2();
    t_max = t_max.cwiseMax(tau.cwiseAbs());
    t_sq += tau.cwiseAbs2();
    if (k > 0) r.tau_variation += (tau - tau_prev).cwiseAbs().sum();
    tau_prev = tau;
    r.s_max = std::max(r.s_max, s.norm());
    r.x_err_max = std::max(r.x_err_max, std::sqrt(e.squaredNorm() + ed.squaredNorm()));
    if (k == K) break;
    const double hstep = Ta / sub;
    for (int n = 0; n < sub; ++n) {  // classical RK4, tau held
      const V a1 = truth.qdd(q, qd, tau);
      const V q2 = q + 0.5 * hstep * qd, v2 = qd + 0.5 * hstep * a1;
      const V a2 = truth.qdd(q2, v2, tau);
      const V q3 = q + 0.5 * hstep * v2, v3 = qd + 0.5 * hstep * a2;
      const V a3 = truth.qdd(q3, v3, tau);
      const V q4 = q + hstep * v3, v4 = qd + hstep * a3;
      const V a4 = truth.qdd(q4, v4, tau);
      q += hstep / 6 * (qd + 2 * v2 + 2 * v3 + v4);
      qd += hstep / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    }
  }
  const double deg = 180 / M_PI, n = static_cast<double>(K + 1);
  r.theta_max_deg = deg * e_max.sum();
  r.theta_rms_deg = deg * (e_sq / n).cwiseSqrt().sum();
  r.tau_max = t_max.sum();
  r.tau_rms = (t_sq / n).cwiseSqrt().sum();
  return r;
}

void expect_close(double ours, double theirs, const std::string& what) {
  EXPECT_NEAR(ours, theirs, 1e-7 * std::max(std::abs(theirs), 1e-9)) << what;
}

}  // namespace

TEST(IndependentPaper3dof, EveryTableIIRunAgreesWithASecondImplementation) {
  const Spec spec = load_spec(test::source_path("specs/paper3dof.yaml"));
  // The numbers the closed form above hard-codes are the spec's.
  ASSERT_EQ(spec.dof(), 3);
  ASSERT_DOUBLE_EQ(spec.robot.bodies[1].mass, 0.782);
  ASSERT_DOUBLE_EQ(spec.robot.bodies[2].mass, 0.782);
  ASSERT_NEAR(spec.robot.bodies[2].placement.p.norm(), 0.23, 1e-15);
  ASSERT_EQ(spec.true_plant.relative.size(), 5u);
  for (double x : spec.true_plant.relative) ASSERT_DOUBLE_EQ(x, spec.true_plant.relative[0]);
  ASSERT_EQ(spec.ctm.timing, "paper");

  int compared = 0;
  for (const SimulationCase& c : table_cases(run_inputs(spec), {}, {}, {})) {
    const int tb = c.tbeta_s ? static_cast<int>(std::lround(*c.tbeta_s / spec.sampling.talpha)) : 1;
    const IndependentRun theirs = run(spec, c.controller, c.payload_kg, tb);
    const RunMetrics ours = simulate(run_inputs(spec), c).metrics;
    const std::string what = c.controller + " payload " + std::to_string(c.payload_kg) +
                             " T_beta ticks " + std::to_string(tb);
    expect_close(ours.theta_max_deg, theirs.theta_max_deg, what + " theta_max_deg");
    expect_close(ours.theta_rms_deg, theirs.theta_rms_deg, what + " theta_rms_deg");
    expect_close(ours.tau_max_Nm, theirs.tau_max, what + " tau_max_Nm");
    expect_close(ours.tau_rms_Nm, theirs.tau_rms, what + " tau_rms_Nm");
    expect_close(ours.s_max, theirs.s_max, what + " s_max");
    expect_close(ours.x_err_max, theirs.x_err_max, what + " x_err_max");
    expect_close(ours.tau_variation_Nm, theirs.tau_variation, what + " tau_variation_Nm");
    ++compared;
  }
  EXPECT_EQ(compared, 15);  // Table II: 3 payloads x (CTM + 2 controllers x 2 T_beta)
}
