// `cdcsynth synth SPEC` with the CLI's defaults (SynthesisOptions{}: vary k_o, k_s, gamma,
// Delta; split lemma; search budget 1500; the final verification certified; the corner
// simulations; the nominal check when nothing is found). Issue 12's target: the Panda in
// <= 60 s. The counters split the wall time as synthesize() reports it (seconds), and say
// whether a set was found. Medians: --benchmark_repetitions=3 --benchmark_report_aggregates_only=true.
#include <benchmark/benchmark.h>

#include <string>

#include "../src/analysis/lemma_cache.hpp"
#include "cdcsynth/studies/synthesis.hpp"

namespace {

using namespace cdcsynth;

void synth(benchmark::State& state, const char* name) {
  const Spec spec = load_spec(std::string(CDCSYNTH_SOURCE_DIR) + "/specs/" + name + ".yaml");
  const SynthesisOptions o;
  double search = 0, verify = 0, simulate = 0, feasible = 0, candidates = 0;
  for (auto _ : state) {
    forget_lemma_results();  // as in a fresh process
    const SynthesisResult r = synthesize(spec, o);
    search += r.seconds_search, verify += r.seconds_verify, simulate += r.seconds_simulate;
    feasible += r.feasible, candidates += r.candidates;
  }
  using C = benchmark::Counter;
  state.counters["search_s"] = C(search, C::kAvgIterations);
  state.counters["verify_s"] = C(verify, C::kAvgIterations);
  state.counters["simulate_s"] = C(simulate, C::kAvgIterations);
  state.counters["feasible"] = C(feasible, C::kAvgIterations);
  state.counters["candidates"] = C(candidates, C::kAvgIterations);
}

}  // namespace

// The paper's 3-DOF arm as the small setting (seconds), then the 7-DOF Panda (a minute).
BENCHMARK_CAPTURE(synth, paper3dof, "paper3dof")->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK_CAPTURE(synth, panda, "panda")->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();

BENCHMARK_MAIN();
