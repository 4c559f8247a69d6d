#pragma once
// Desired trajectories q_d(t), q'_d(t), q''_d(t): the corrected cycloidal profile of
// Section 4 (notes.md erratum), a quintic point-to-point, or a CSV of (t, q_d) rows
// interpolated by natural cubic splines. After the duration every profile holds still; up to
// and including it each is the formula (the spline's last segment at t = T, so that q'_d is
// continuous on [0, T], the set the bounds are taken over).
#include <memory>
#include <vector>

#include "cdcsynth/model/run_inputs.hpp"

namespace cdcsynth {

struct TrajectoryPoint {
  VecN q, qd, qdd;  // rad, rad/s, rad/s^2
};

/// A natural cubic spline's data: knots t_k (s), values q_k (rad) and second derivatives m_k
/// (rad/s^2, m_0 = m_last = 0), as the double code computed them. On [t_k, t_k+1], with
/// h = t_k+1 - t_k, A = (t_k+1 - t)/h and B = (t - t_k)/h:
///   q = A q_k + B q_k+1 + ((A^3 - A) m_k + (B^3 - B) m_k+1) h^2/6,
///   q' = (q_k+1 - q_k)/h - (3A^2 - 1) h m_k/6 + (3B^2 - 1) h m_k+1/6,   q'' = A m_k + B m_k+1.
/// The certified bounds take these numbers as exact data (certify_eval.cpp, desired_enclosure).
struct SplineKnots {
  std::vector<double> t;
  std::vector<VecN> q, m2;
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  /// The spline behind a CSV trajectory, or nullptr for a closed-form profile.
  virtual const SplineKnots* spline() const { return nullptr; }
  virtual TrajectoryPoint at(double t) const = 0;
  virtual double duration() const = 0;  // s
  virtual int dof() const = 0;
};

/// Builds the trajectory a spec describes. Throws InputError for a malformed CSV
/// (naming the file and line).
std::unique_ptr<Trajectory> make_trajectory(const TrajectorySpec& spec, int dof);

/// Cycloidal: q = q_i + dq (t/T - sin(2 pi t/T) / (2 pi)), at rest at both ends.
/// With T = 2 s this is the paper's profile with the sin term divided by pi (notes.md).
std::unique_ptr<Trajectory> cycloidal(const VecN& q_init, const VecN& q_final, double T);
/// Quintic: q = q_i + dq (10 u^3 - 15 u^4 + 6 u^5), u = t/T; zero velocity and acceleration at both ends.
std::unique_ptr<Trajectory> quintic(const VecN& q_init, const VecN& q_final, double T);

}  // namespace cdcsynth
