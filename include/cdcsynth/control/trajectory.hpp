#pragma once
// Desired trajectories q_d(t), q'_d(t), q''_d(t): the corrected cycloidal profile of
// Section 4 (notes.md erratum), a quintic point-to-point, or a CSV of (t, q_d) rows
// interpolated by natural cubic splines. After the duration every profile holds still.
#include <memory>
#include <vector>

#include "cdcsynth/model/run_inputs.hpp"

namespace cdcsynth {

struct TrajectoryPoint {
  VecN q, qd, qdd;  // rad, rad/s, rad/s^2
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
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
