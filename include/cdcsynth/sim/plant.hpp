#pragma once
// The true plant (1) as a continuous-time system x' = f(x, tau), x = [q; q'], integrated by
// fixed-step classical Runge-Kutta (RK4) while a zero-order hold keeps tau constant. It is
// built from the true description (parameter errors and payload included); the
// controllers never see it.
#include <memory>

#include "cdcsynth/dynamics/forward_kernel.hpp"
#include "cdcsynth/dynamics/model.hpp"

namespace cdcsynth {

/// Which forward dynamics integrates the plant: the specialised kernel (the default, the
/// simulation's hot path) or the generic templated engine (the reference; kept for tests
/// and as the benchmarks' baseline). Both compute (3); they differ by rounding.
enum class PlantEngine { kernel, generic };

class RigidBodyPlant {
 public:
  explicit RigidBodyPlant(const RobotDescription& true_robot,
                          PlantEngine engine = PlantEngine::kernel);
  void set_state(const VecN& q, const VecN& qd);
  /// Integrates over `duration` seconds in `steps` equal RK4 steps with tau held.
  /// Throws NumericalError (from forward dynamics) when D(q) stops being positive definite.
  void advance(const VecN& tau, double duration, int steps);
  const VecN& q() const { return q_; }
  const VecN& qd() const { return qd_; }
  int dof() const { return model_.n; }

 private:
  const VecN& acceleration(const VecN& q, const VecN& qd, const VecN& tau);
  Model model_;
  Data data_;
  std::unique_ptr<const ForwardKernel> kernel_;  // null: the generic engine
  VecN q_, qd_;
};

}  // namespace cdcsynth
