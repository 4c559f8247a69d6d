// The torque constraint's simulations: every corner of the uncertainty set, in parallel.
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/io/parallel.hpp"
#include "cdcsynth/studies/synthesis.hpp"

namespace cdcsynth {

std::vector<CornerRun> simulate_corners(const RunInputs& in, const ProposedGains& gains,
                                        ControllerKind controller, double tbeta,
                                        const std::vector<PlantPoint>& corners, int threads) {
  std::vector<CornerRun> out(corners.size());
  parallel_for(corners.size(), threads, [&](size_t k) {
    CornerRun& c = out[k];
    for (double r : corners[k].relative) c.corner += r >= 0 ? '+' : '-';
    c.point = corners[k], c.tbeta = tbeta;
    SimulationCase run{controller_info(controller).name, corners[k].payload, tbeta, corners[k].relative};
    run.gains = gains;
    try {
      c.metrics = simulate(in, run).metrics;
    } catch (const NumericalError& e) {
      c.diverged = true, c.note = e.what();
    }
  });
  return out;
}

}  // namespace cdcsynth
