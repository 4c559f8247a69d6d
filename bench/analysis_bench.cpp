// Analysis throughput: evaluations of the disturbance (34)-(35) per second, and the wall
// time of a full `analyze`: sampled bounds only (all lemma variants, the spec's T_beta list,
// default budget), and what `cdcsynth analyze SPEC` runs with its defaults (certified upper
// bounds, then the nominal-point check when not certified), with each part also alone.
// Medians: --benchmark_repetitions=3 --benchmark_report_aggregates_only=true. The CPU column of
// the wall-time benches is the whole process's (every thread): on a shared machine the wall
// time depends on the load, the CPU time much less.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <algorithm>
#include <string>
#include <vector>

#include "../src/analysis/disturbance_evaluator.hpp"
#include "../src/analysis/lemma_cache.hpp"
#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/analysis/nominal.hpp"
#include "cdcsynth/model/spec.hpp"

namespace {

using namespace cdcsynth;

std::string spec_path(const char* name) { return std::string(CDCSYNTH_SOURCE_DIR) + "/specs/" + name + ".yaml"; }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void disturbance_evaluations(benchmark::State& state, const char* name) {
  const Spec spec = load_spec(spec_path(name));
  const DisturbanceProblem pr = make_disturbance_problem(run_inputs(spec), spec.gains, 0.01);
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

// Sampled lower bounds only (`analyze --no-certify --no-nominal`).
void full_analyze(benchmark::State& state, const char* name) {
  const Spec spec = load_spec(spec_path(name));
  for (auto _ : state) {
    forget_lemma_results();  // as in a fresh process
    benchmark::DoNotOptimize(run_analysis(run_inputs(spec), AnalysisOptions{}).seconds);
  }
}

// `cdcsynth analyze SPEC` with the CLI's defaults (src/cli/cmd_analyze.cpp): sampled bounds,
// certified upper bounds, and the nominal check when the outcome is not certified. The
// counters split the wall time into its parts (seconds).
void analyze_cli_defaults(benchmark::State& state, const char* name) {
  const Spec spec = load_spec(spec_path(name));
  AnalysisOptions opt;
  opt.certify = true;
  double sampled = 0, certify = 0, nominal = 0;
  for (auto _ : state) {
    forget_lemma_results();  // as in a fresh process: the analysis computes them, the nominal check reuses them
    const AnalysisResult r = run_analysis(run_inputs(spec), opt);
    sampled += r.seconds, certify += r.certify_seconds;
    const CheckOutcome first = check_outcome(r);
    if (!(first.certified && first.proven)) {
      const auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(cdcsynth::nominal_check(run_inputs(spec), opt).failures.size());
      nominal += seconds_since(t0);
    }
  }
  state.counters["sampled_s"] = benchmark::Counter(sampled, benchmark::Counter::kAvgIterations);
  state.counters["certify_s"] = benchmark::Counter(certify, benchmark::Counter::kAvgIterations);
  state.counters["nominal_s"] = benchmark::Counter(nominal, benchmark::Counter::kAvgIterations);
}

// The nominal-point check alone (nominal.hpp), as analyze runs it after a failed certification.
void nominal_check(benchmark::State& state, const char* name) {
  const Spec spec = load_spec(spec_path(name));
  AnalysisOptions opt;
  opt.certify = true;  // as analyze passes it; nominal_check turns certification off itself
  for (auto _ : state) {
    forget_lemma_results();  // as if alone in a fresh process (after an analyze they are known)
    benchmark::DoNotOptimize(cdcsynth::nominal_check(run_inputs(spec), opt).failures.size());
  }
}

// The baseline for nominal_check: the same runs with the three changes one after the other
// (as nominal_check ran them before they ran side by side), from the public API: the
// nominal runs, then gamma/10, T_beta/10 and no armature for the tight variant, the one
// that fails at the Panda's nominal point (nominal_check's own choice, checked below).
void nominal_check_serial_changes(benchmark::State& state, const char* name) {
  const Spec spec = load_spec(spec_path(name));
  AnalysisOptions opt;
  opt.certify = false;
  NominalOptions first_only;
  first_only.what_if = false;
  for (auto _ : state) {
    forget_lemma_results();
    const NominalCheck c = cdcsynth::nominal_check(run_inputs(spec), opt, first_only);
    AnalysisOptions change = opt;
    change.variants = {LemmaVariant::Tight};
    const UncertaintySet point = nominal_uncertainty(spec.uncertainty);
    RunInputs nominal = run_inputs(spec);
    nominal.uncertainty = &point;
    RunInputs s = nominal;
    const double tb = spec.sampling.tbeta.front();
    change.tbeta = {tb};
    s.gains.gamma *= 0.1;
    benchmark::DoNotOptimize(run_analysis(s, change).seconds);
    change.tbeta = {std::max(spec.sampling.talpha, std::round(0.1 * tb / spec.sampling.talpha) * spec.sampling.talpha)};
    benchmark::DoNotOptimize(run_analysis(nominal, change).seconds);
    RobotDescription bare = spec.robot;
    for (Body& b : bare.bodies) b.armature = 0.0;
    s = nominal;
    s.robot = &bare;
    change.tbeta = {tb};
    benchmark::DoNotOptimize(run_analysis(s, change).seconds);
    bool tight_only = !c.failures.empty();
    for (const NominalFailure& f : c.failures)
      tight_only = tight_only && (f.variant == LemmaVariant::Tight || f.variant == LemmaVariant::Paper);
    if (!tight_only) state.SkipWithError("the failing variants are not {paper, tight}: not what nominal_check runs");
  }
}

}  // namespace

BENCHMARK_CAPTURE(disturbance_evaluations, paper3dof, "paper3dof");
BENCHMARK_CAPTURE(disturbance_evaluations, puma560, "puma560");
BENCHMARK_CAPTURE(full_analyze, paper3dof, "paper3dof")->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();
BENCHMARK_CAPTURE(full_analyze, puma560, "puma560")->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
// Published URDFs (issue 12's target: `cdcsynth analyze specs/panda.yaml`, i.e.
// analyze_cli_defaults/panda, in <= 5 s).
BENCHMARK_CAPTURE(disturbance_evaluations, panda, "panda");
BENCHMARK_CAPTURE(full_analyze, ur5, "ur5")->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK_CAPTURE(full_analyze, panda, "panda")->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK_CAPTURE(nominal_check, panda, "panda")->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK_CAPTURE(nominal_check_serial_changes, panda, "panda")->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK_CAPTURE(analyze_cli_defaults, panda, "panda")->Unit(benchmark::kSecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();

BENCHMARK_MAIN();
