// Analysis throughput: evaluations of the disturbance (34)-(35) per second, and the wall
// time of a full `analyze` (all lemma variants, the spec's T_beta list, default budget).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "../src/analysis/disturbance_evaluator.hpp"
#include "cdcsynth/analysis/analysis.hpp"

namespace {

std::string spec_path(const char* name) { return std::string(CDCSYNTH_SOURCE_DIR) + "/specs/" + name + ".yaml"; }

void disturbance_evaluations(benchmark::State& state, const char* name) {
  using namespace cdcsynth;
  const Spec spec = load_spec(spec_path(name));
  const DisturbanceProblem pr = make_disturbance_problem(spec, spec.gains, 0.01);
  DisturbanceEvaluator ev(pr);
  const SearchLayout at = pr.layout();
  std::vector<double> x(at.size(), 0.0);
  for (int i = at.e(); i < at.relative(); ++i) x[i] = 0.001 * i;  // e, e', s
  x[at.payload()] = 0.5 * spec.uncertainty.payload_max;
  long k = 0;
  for (auto _ : state) {
    x[0] = (k++ % 2000) * 1e-3;
    benchmark::DoNotOptimize(ev.evaluate(x.data()).norm_n);
  }
  state.SetItemsProcessed(state.iterations());  // items/s = evaluations of n per second
}

void full_analyze(benchmark::State& state, const char* name) {
  using namespace cdcsynth;
  const Spec spec = load_spec(spec_path(name));
  for (auto _ : state) benchmark::DoNotOptimize(run_analysis(spec, AnalysisOptions{}).seconds);
}

BENCHMARK_CAPTURE(disturbance_evaluations, paper3dof, "paper3dof");
BENCHMARK_CAPTURE(disturbance_evaluations, puma560, "puma560");
BENCHMARK_CAPTURE(full_analyze, paper3dof, "paper3dof")->Unit(benchmark::kSecond)->Iterations(3);
BENCHMARK_CAPTURE(full_analyze, puma560, "puma560")->Unit(benchmark::kSecond)->Iterations(1);
// Published URDFs (issue 12's target: the 7-joint Panda in <= 5 s).
BENCHMARK_CAPTURE(disturbance_evaluations, panda, "panda");
BENCHMARK_CAPTURE(full_analyze, ur5, "ur5")->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(full_analyze, panda, "panda")->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
