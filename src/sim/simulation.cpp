// The simulation loop: tick, measure, control, record, hold, integrate.
#include "cdcsynth/sim/simulation.hpp"

#include "cdcsynth/io/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <thread>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/sim/exported.hpp"
#include "cdcsynth/sim/plant.hpp"

namespace cdcsynth {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(int n)
      : e_max_(VecN::Zero(n)), e_sq_(VecN::Zero(n)), tau_max_(VecN::Zero(n)),
        tau_sq_(VecN::Zero(n)), tau_prev_(VecN::Zero(n)), qd_max_(VecN::Zero(n)),
        saturated_(n, 0), fast_(n, 0) {}

  /// Limits: joint i's torque command was past its limit; its speed past its limit.
  void add_limits(const VecN& qd, const std::vector<bool>& saturated, const RobotDescription& r) {
    qd_max_ = qd_max_.cwiseMax(qd.cwiseAbs());
    for (int i = 0; i < qd.size(); ++i) {
      saturated_[i] += saturated[i];
      fast_[i] += i < int(r.qd_limit.size()) && std::fabs(qd[i]) > r.qd_limit[i];
    }
  }

  void add(const VecN& e, const VecN& edot, const VecN& s, const VecN& tau) {
    e_max_ = e_max_.cwiseMax(e.cwiseAbs());
    e_sq_ += e.cwiseAbs2();
    tau_max_ = tau_max_.cwiseMax(tau.cwiseAbs());
    tau_sq_ += tau.cwiseAbs2();
    if (count_ > 0) m_.tau_variation_Nm += (tau - tau_prev_).cwiseAbs().sum();
    tau_prev_ = tau;
    m_.s_max = std::max(m_.s_max, s.norm());
    m_.s_max_inf = std::max(m_.s_max_inf, s.cwiseAbs().maxCoeff());
    m_.x_err_max = std::max(m_.x_err_max, std::sqrt(e.squaredNorm() + edot.squaredNorm()));
    m_.e_max_inf = std::max(m_.e_max_inf, e.cwiseAbs().maxCoeff());
    m_.edot_max_inf = std::max(m_.edot_max_inf, edot.cwiseAbs().maxCoeff());
    ++count_;
  }

  RunMetrics finish() {
    const double n = static_cast<double>(count_);
    m_.theta_max_deg = kDeg * e_max_.sum();
    m_.theta_rms_deg = kDeg * (e_sq_ / n).cwiseSqrt().sum();
    m_.tau_max_Nm = tau_max_.sum();
    m_.tau_rms_Nm = (tau_sq_ / n).cwiseSqrt().sum();
    m_.tau_max_per_joint.assign(tau_max_.data(), tau_max_.data() + tau_max_.size());
    m_.qd_max_per_joint.assign(qd_max_.data(), qd_max_.data() + qd_max_.size());
    for (size_t i = 0; i < saturated_.size(); ++i) {
      m_.saturated_fraction.push_back(saturated_[i] / n);
      m_.velocity_exceeded_fraction.push_back(fast_[i] / n);
    }
    m_.samples = count_;
    return m_;
  }

 private:
  VecN e_max_, e_sq_, tau_max_, tau_sq_, tau_prev_, qd_max_;
  std::vector<long> saturated_, fast_;
  long count_ = 0;
  RunMetrics m_;
};

std::string describe(const SimulationCase& c) {
  std::ostringstream o;
  o << c.controller << " (payload " << c.payload_kg << " kg";
  if (c.tbeta_s) o << ", T_beta " << format_duration(*c.tbeta_s);
  o << ")";
  return o.str();
}

// NaN, or a joint past its limit, at tick k: stop with the time and the joint. Called at
// every tick, so the message is only built when there is something to say.
void check_state(const RobotDescription& robot, const RigidBodyPlant& plant, double t,
                 const SimulationCase& c) {
  for (int i = 0; i < plant.dof(); ++i) {
    const double q = plant.q()[i], qd = plant.qd()[i];
    const double lo = i < int(robot.q_min.size()) ? robot.q_min[i] : -INFINITY;
    const double hi = i < int(robot.q_max.size()) ? robot.q_max[i] : INFINITY;
    const bool finite = std::isfinite(q) && std::isfinite(qd);
    if (finite && q >= lo && q <= hi) continue;
    const std::string joint = "joint " + std::to_string(i + 1) + " (" + robot.bodies[i].name + ")";
    std::ostringstream o;
    o << "simulate: " << describe(c) << " diverged at t = " << t << " s: ";
    if (!finite)
      o << joint << " state is not finite (q = " << q << " rad, q' = " << qd << " rad/s)";
    else
      o << joint << " q = " << q << " rad is past its limit [" << lo << ", " << hi << "] rad";
    throw NumericalError(o.str());
  }
}

}  // namespace

RunResult simulate(const RunInputs& run, const SimulationCase& c, SampleObserver* observer) {
  const int n = run.dof();
  const auto trajectory = make_trajectory(run.trajectory, n);
  const ProposedGains& gains = c.gains ? *c.gains : run.gains;
  const auto controller = c.exported_dir.empty()
                              ? make_controller(c.controller, run, gains, *trajectory, c.tbeta_s,
                                                c.interpolate_feedforward)
                              : make_exported_controller(c.exported_dir, run.dof(), run.sampling.talpha);
  PlantPoint point;
  point.relative = c.relative;
  point.payload = c.payload_kg;
  const RobotDescription truth = perturbed(*run.robot, *run.uncertainty, point);
  RigidBodyPlant plant(truth, c.engine);

  const double talpha = run.sampling.talpha;
  const long K = tick_period(trajectory->duration(), talpha, "trajectory.duration").ticks;
  const TrajectoryPoint start = trajectory->at(0.0);
  plant.set_state(run.initial_q ? *run.initial_q : start.q,
                  run.initial_qd ? *run.initial_qd : start.qd);

  SlidingSurface surface(gains.kv, gains.kp, talpha);  // the metric's s, (74)-(75)
  MetricsAccumulator metrics(n);
  Measurement y{plant.q(), plant.qd()};
  std::vector<bool> saturated(n, false);
  for (long k = 0; k <= K; ++k) {
    const double t = k * talpha;
    y.q = plant.q();
    y.qd = plant.qd();
    const TrajectoryPoint d = trajectory->at(t);
    const VecN& command = run_tick(*controller, k, y, d);
    // Torque saturation: the drives deliver at most their limit.
    VecN tau = command;
    for (int i = 0; i < n; ++i) {
      const double lim = i < int(truth.torque_limit.size()) ? truth.torque_limit[i] : INFINITY;
      saturated[i] = std::fabs(command[i]) > lim;
      if (c.saturate && saturated[i]) tau[i] = std::copysign(lim, command[i]);
    }
    metrics.add_limits(y.qd, saturated, truth);
    const VecN e = y.q - d.q, edot = y.qd - d.qd;
    const VecN& s = surface.update(k, e, edot);
    // The torque metrics and observers see the command (what the controller needs, to
    // compare with the limits); the plant gets tau, saturated.
    metrics.add(e, edot, s, command);
    if (observer) observer->on_sample({k, t, y, d, e, edot, s, command});
    if (k == K) break;
    try {
      plant.advance(tau, talpha, run.sampling.substeps);
    } catch (const NumericalError& err) {
      std::ostringstream o;
      o << "simulate: " << describe(c) << " diverged between t = " << t << " s and "
        << t + talpha << " s: " << err.what();
      throw NumericalError(o.str());
    }
    check_state(truth, plant, (k + 1) * talpha, c);
  }
  return {c, metrics.finish()};
}

std::vector<RunResult> simulate_all(const RunInputs& run, const std::vector<SimulationCase>& cases,
                                    int threads) {
  std::vector<std::optional<RunResult>> results(cases.size());
  parallel_for(cases.size(), threads, [&](size_t i) { results[i] = simulate(run, cases[i]); });
  std::vector<RunResult> out;
  for (std::optional<RunResult>& r : results) out.push_back(std::move(*r));
  return out;
}

std::vector<SimulationCase> table_cases(const RunInputs& run, const std::vector<std::string>& controllers,
                                        const std::vector<double>& payloads,
                                        const std::vector<double>& tbetas) {
  std::vector<std::string> names = controllers;
  if (names.empty()) names = run.controllers;
  if (names.empty()) names = default_controllers();  // CTM, Theorem 1, Theorem 2 (Table II)
  const std::vector<double>& masses = payloads.empty() ? run.payloads : payloads;
  const std::vector<double>& periods = tbetas.empty() ? run.sampling.tbeta : tbetas;
  std::vector<SimulationCase> cases;
  for (double m : masses)
    for (const std::string& name : names) {
      SimulationCase c;
      c.controller = name;
      c.payload_kg = m;
      c.relative = run.true_plant.relative;
      if (is_ctm(name)) {
        cases.push_back(c);
        continue;
      }
      for (double tb : periods) {
        c.tbeta_s = tb;
        cases.push_back(c);
      }
    }
  return cases;
}

SamplingFlag sampling_flag(const ProposedGains& g, double talpha) {
  SamplingFlag f;
  const double slope = g.delta > 0 ? g.ks + g.ko / g.delta : INFINITY;
  f.gain_times_talpha = slope * talpha;
  std::ostringstream o;
  o << "(k_s + k_o/Delta) T_alpha = " << f.gain_times_talpha;
  if (f.gain_times_talpha < 1) {
    f.level = "ok";
    o << " < 1: inside the boundary layer the sampled feedback shrinks s monotonically (no added risk from sampling)";
  } else if (f.gain_times_talpha < 1.5) {
    f.level = "overshoot";
    o << " is between 1 and 1.5: inside the boundary layer s changes sign every tick while it shrinks (an oscillation inside the layer, no risk to ||s|| <= gamma)";
  } else if (f.gain_times_talpha < 2) {
    f.level = "near 2";
    o << " is between 1.5 and 2, near the sampled loop's stability limit 2: a risk of chattering that the continuous-time theorem does not cover";
  } else {
    f.level = "above 2";
    o << " >= 2: inside the boundary layer the sampled feedback is unstable (|1 - (k_s + k_o/Delta) T_alpha| > 1: ||s|| grows from tick to tick while s is inside the layer), a risk that ||s|| <= gamma fails which the continuous-time theorem does not cover; the run's max ||s|| says whether it did";
  }
  f.message = o.str();
  return f;
}

}  // namespace cdcsynth
