#include "disturbance_evaluator.hpp"

#include <cmath>
#include <limits>

#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"

namespace cdcsynth {

SearchLayout::Slot SearchLayout::at(int i) const {
  if (i == time()) return {Group::Time, 0};
  if (i < edot()) return {Group::E, i - e()};
  if (i < s()) return {Group::Edot, i - edot()};
  if (i < relative()) return {Group::S, i - s()};
  if (i < payload()) return {Group::Relative, i - relative()};
  return {Group::Payload, 0};
}

int DisturbanceProblem::sample_index(double t) const {
  // The tick holding t (1e-9 of a tick absorbs the round-off of t = k T_beta computed in
  // seconds), clamped as a double first: t / T_alpha may exceed every integer (a point far
  // outside the span). Then the controllers' integer rule: event j = tick / ticks.
  const double last_tick = static_cast<double>(samples()) * static_cast<double>(period.ticks) - 1;
  const long tick = static_cast<long>(std::clamp(std::floor(t / talpha + 1e-9), 0.0, std::max(0.0, last_tick)));
  return static_cast<int>(std::min<long>(tick / period.ticks, samples() - 1));
}

DisturbanceProblem make_disturbance_problem(const RunInputs& run, const ProposedGains& gains,
                                            double tbeta) {
  return make_disturbance_problem(*run.robot, *run.uncertainty, run.trajectory, gains, tbeta, run.sampling.talpha);
}

DisturbanceProblem make_disturbance_problem(const RobotDescription& robot, const UncertaintySet& uncertainty,
                                            const TrajectorySpec& trajectory, const ProposedGains& gains,
                                            double tbeta, double talpha) {
  if (!(tbeta > 0)) throw InputError("--tbeta", "T_beta must be a positive duration");
  DisturbanceProblem pr;
  pr.n = robot.dof();
  pr.uncertainty = uncertainty;
  pr.p = pr.uncertainty.size();
  if (pr.p > kMaxParameters)
    throw InputError("uncertainty", "at most " + std::to_string(kMaxParameters) + " uncertain parameters");
  pr.period = tick_period(tbeta, talpha, "tbeta");
  pr.talpha = talpha;
  pr.tbeta = pr.period.seconds;
  pr.kv = gains.kv, pr.kp = gains.kp, pr.ks = gains.ks;
  pr.model = build_model(robot);
  pr.trajectory = make_trajectory(trajectory, pr.n);
  pr.trajectory_spec = trajectory;
  pr.duration = pr.trajectory->duration();
  // (30)-(31): the feedforward terms are computed at q_d(k T_beta) and held.
  Data data(pr.n);
  const int K = static_cast<int>(checked_count(pr.duration / tbeta + 1e-9 + 1, limits::kMaxFeedforwardSamples, "tbeta",
                                              "the number of held feedforward samples (duration / T_beta + 1)"));
  for (int k = 0; k < K; ++k) {
    const TrajectoryPoint d = pr.trajectory->at(pr.sample_time(k));
    pr.qbar.push_back(d.q), pr.qdbar.push_back(d.qd), pr.qddbar.push_back(d.qdd);
    pr.Dhat.push_back(mass_matrix(pr.model, data, d.q));
    pr.hhat.push_back(bias_torque(pr.model, data, d.q, d.qd));
  }
  for (int i = 0; i < pr.n; ++i) {
    const Body& b = robot.bodies[i];
    pr.mass[i] = b.mass, pr.com[i] = b.com, pr.inertia_com[i] = b.inertia;
    pr.placement_p[i] = b.placement.p;
    pr.armature[i] = b.armature, pr.viscous[i] = b.viscous, pr.coulomb[i] = b.coulomb;
  }
  pr.tool_p = robot.tool.p;
  pr.tool_R = robot.tool.R;
  return pr;
}

DisturbanceEvaluator::DisturbanceEvaluator(const DisturbanceProblem& problem)
    : pr_(problem), plant_(problem.model), data_(problem.n) {
  const int n = pr_.n;
  D_.resize(n, n), gram_.resize(n, n), h_.resize(n), q_.resize(n), qd_.resize(n), v_.resize(n);
  out_.n.resize(n), out_.dD.resize(n, n);
}

// The same perturbation as perturbed() + build_model(), on fixed-size storage.
void DisturbanceEvaluator::set_plant(const double* relative, double payload) {
  const int n = pr_.n;
  std::array<double, kMaxDof> m = pr_.mass;
  std::array<Vec3, kMaxDof> c = pr_.com, pp = pr_.placement_p;
  std::array<Mat3, kMaxDof> I = pr_.inertia_com;
  std::array<double, kMaxDof> arm = pr_.armature, vis = pr_.viscous, cou = pr_.coulomb;
  Vec3 tool = pr_.tool_p;
  for (int k = 0; k < pr_.p; ++k) {
    const UncertainParameter& par = pr_.uncertainty.parameters[k];
    const double f = 1.0 + relative[k];
    switch (par.kind) {
      case ParameterKind::Mass: m[par.body] *= f; break;
      case ParameterKind::Inertia: I[par.body] *= f; break;
      // The drive train enters D (armature, so dD of (35)) and h (friction, so n of (34)).
      case ParameterKind::Armature: arm[par.body] *= f; break;
      case ParameterKind::Viscous: vis[par.body] *= f; break;
      case ParameterKind::Coulomb: cou[par.body] *= f; break;
      case ParameterKind::Length:
        c[par.body] *= f;
        if (par.body + 1 < n) pp[par.body + 1] *= f; else tool *= f;
        break;
    }
  }
  if (payload > 0) {  // add_payload: the payload body at the (perturbed) tool frame
    const UncertaintySet& u = pr_.uncertainty;
    const double share = u.payload_max > 0.0 ? payload / u.payload_max : 0.0;
    merge_rigid(m[n - 1], c[n - 1], I[n - 1], payload, pr_.tool_R * u.payload_com + tool,
                share * (pr_.tool_R * u.payload_inertia * pr_.tool_R.transpose()));
  }
  for (int i = 0; i < n; ++i) {
    plant_.armature[i] = arm[i], plant_.viscous[i] = vis[i], plant_.coulomb[i] = cou[i];
    plant_.p_placement[i] = pp[i];
    plant_.mass[i] = m[i];
    plant_.com[i] = c[i];
    plant_.first_moment[i] = m[i] * c[i];
    plant_.inertia_origin[i] = I[i] + m[i] * (c[i].squaredNorm() * Mat3::Identity() - c[i] * c[i].transpose());
  }
}

const DisturbanceValue& DisturbanceEvaluator::evaluate(const double* x, int sample, bool need_n, bool need_norm_dD) {
  ++evaluations_;
  const int n = pr_.n;
  const double t = x[SearchLayout::time()];
  const int k = sample < 0 ? pr_.sample_index(t) : sample;
  const TrajectoryPoint d = pr_.trajectory->at(t);
  const SearchLayout at = pr_.layout();
  const Eigen::Map<const Eigen::VectorXd> e(x + at.e(), n), edot(x + at.edot(), n), s(x + at.s(), n);
  set_plant(x + at.relative(), x[at.payload()]);
  q_ = d.q + e;
  qd_ = d.qd + edot;
  D_ = mass_matrix(plant_, data_, q_);
  llt_.compute(D_);
  if (llt_.info() != Eigen::Success)
    throw NumericalError("disturbance (34): the true plant's D(q) is not positive definite");
  out_.dD = llt_.solve(pr_.Dhat[k]);  // (35)
  out_.dD.diagonal().array() -= 1.0;
  if (need_norm_dD) {  // (38): ||dD||_2 = sqrt(largest eigenvalue of dD^T dD)
    gram_.noalias() = out_.dD.transpose() * out_.dD;
    eig_.compute(gram_, Eigen::EigenvaluesOnly);
    out_.norm_dD = std::sqrt(std::max(0.0, eig_.eigenvalues()(n - 1)));
  } else {
    out_.norm_dD = std::numeric_limits<double>::quiet_NaN();  // not computed: never a stale value
  }
  out_.sum_dD = out_.dD.cwiseAbs().sum();
  if (need_n) {
    h_ = bias_torque(plant_, data_, q_, qd_);
    // (34), corrected: dD [q''bar_d - Kv e' - Kp e - ks s] + [q''bar_d - q''_d] + D^-1 [h^_d - h]
    v_ = pr_.qddbar[k] - pr_.kv.cwiseProduct(edot) - pr_.kp.cwiseProduct(e) - pr_.ks * s;
    out_.n.noalias() = out_.dD * v_;
    out_.n += pr_.qddbar[k] - d.qdd;
    h_ = pr_.hhat[k] - h_;
    llt_.solveInPlace(h_);
    out_.n += h_;
    out_.norm_n = out_.n.norm();
    out_.sum_n = out_.n.cwiseAbs().sum();
  }
  return out_;
}

}  // namespace cdcsynth
