// Closed-loop simulation cost: one 2 s theorem1 run (T_alpha = 1 ms, RK4 step 0.1 ms:
// 80 000 forward-dynamics evaluations) on paper3dof and on puma560 (the spec's cycloidal
// trajectory), and the whole Table II (15 runs) on paper3dof.
// Targets (issue 4): < 5 ms, < 20 ms, < 0.2 s. Run with --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true for medians.
#include <benchmark/benchmark.h>

#include "../src/analysis/lemma_cache.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/sim/simulation.hpp"
#include "cdcsynth/studies/validation.hpp"

using namespace cdcsynth;

namespace {

const Spec& spec(const char* name) {
  static const Spec paper = load_spec(std::string(CDCSYNTH_SOURCE_DIR) + "/specs/paper3dof.yaml");
  static const Spec puma = load_spec(std::string(CDCSYNTH_SOURCE_DIR) + "/specs/puma560.yaml");
  return std::string(name) == "puma560" ? puma : paper;
}

void theorem1_run(benchmark::State& state, const char* name, PlantEngine engine) {
  const Spec& s = spec(name);
  SimulationCase c{"theorem1", s.payloads.back(), 0.01, s.true_plant.relative, false};
  c.engine = engine;
  for (auto _ : state) benchmark::DoNotOptimize(simulate(run_inputs(s), c).metrics.theta_max_deg);
}

void table2(benchmark::State& state) {
  const Spec& s = spec("paper3dof");
  const auto cases = table_cases(run_inputs(s), {}, {}, {});
  for (auto _ : state)
    for (const SimulationCase& c : cases) benchmark::DoNotOptimize(simulate(run_inputs(s), c).metrics.tau_rms_Nm);
}

// The same 15 runs spread over the machine's 2 cores (simulate_all), against the serial
// loop above as the baseline in the same process.
void table2_two_threads(benchmark::State& state) {
  const Spec& s = spec("paper3dof");
  const auto cases = table_cases(run_inputs(s), {}, {}, {});
  for (auto _ : state) benchmark::DoNotOptimize(simulate_all(run_inputs(s), cases, 2).size());
}

// `simulate --validate --samples 10` on Drake's Panda (issue 12's target: <= 20 s): the
// corners of the uncertainty set (a seeded subset of 256) and 10 random points, the
// analysis included.
void panda_validate10(benchmark::State& state) {
  const Spec s = load_spec(std::string(CDCSYNTH_SOURCE_DIR) + "/specs/panda.yaml");
  ValidationOptions o;
  o.samples = 10;
  o.seed = s.analysis.seed;
  for (auto _ : state) {
    forget_lemma_results();  // as in a fresh process
    benchmark::DoNotOptimize(validate(s, o).exit_code());
  }
}

}  // namespace

// The plant on the simulation's kernel (what `simulate` runs) and, as the baseline in the
// same process, on the generic templated engine.
BENCHMARK_CAPTURE(theorem1_run, paper3dof, "paper3dof", PlantEngine::kernel)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(theorem1_run, paper3dof_generic_engine, "paper3dof", PlantEngine::generic)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(theorem1_run, puma560, "puma560", PlantEngine::kernel)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(theorem1_run, puma560_generic_engine, "puma560", PlantEngine::generic)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(table2)->Unit(benchmark::kMillisecond);
BENCHMARK(table2_two_threads)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(panda_validate10)->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK_MAIN();
