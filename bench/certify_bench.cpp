// Certified bounds: boxes bounded per second (a fixed box budget, no stopping by tolerance)
// and the wall time of one certified bound to the default 1 % tolerance, from the sampled
// lower bound, on paper3dof (split, payload 0-0.5 kg); boxes per second from the lower bound
// with and without the second-order form (paper3dof, and puma560's subset form); the tight
// variant without payload (M's time, N's boxes per second); the paper variant's M over every
// configuration.
// Medians over the repetitions.
#include <benchmark/benchmark.h>

#include <string>

#include "cdcsynth/analysis/certify.hpp"
#include "cdcsynth/analysis/lemma.hpp"
#include "cdcsynth/model/spec.hpp"

namespace {

using namespace cdcsynth;

struct Setup {
  Spec spec;
  LemmaConstants lemma;
  DisturbanceProblem problem;
  Setup(const char* name, double tbeta, bool payload = true)
      : spec(without_payload(load_spec(std::string(CDCSYNTH_SOURCE_DIR) + "/specs/" + name + ".yaml"), !payload)),
        lemma(compute_lemma(spec.gains.kv, spec.gains.kp)),
        problem(make_disturbance_problem(run_inputs(spec), spec.gains, tbeta)) {}
  static Spec without_payload(Spec s, bool drop) {
    if (drop) s.uncertainty.payload_min = s.uncertainty.payload_max = 0;
    return s;
  }
  BoundTask task(BoundKind k, LemmaVariant v) const {
    BoundTask t;
    t.problem = &problem;
    t.kind = k;
    t.gamma = spec.gains.gamma;
    t.neighbourhood = neighbourhood(lemma, v, k == BoundKind::N_inf || k == BoundKind::M_inf, t.gamma);
    t.budget = spec.analysis.budget;
    return t;
  }
};

void boxes_per_second(benchmark::State& state, const char* name, BoundKind kind) {
  const Setup s(name, 0.01);
  const BoundTask task = s.task(kind, LemmaVariant::Split);
  CertifyOptions opt;
  opt.tol = 0;  // never converges: bounds exactly max_boxes boxes
  opt.max_boxes = 2000;
  opt.max_seconds = 1e9;
  long boxes = 0;
  for (auto _ : state) boxes += certify_bound(task, 0.0, opt).boxes;
  state.SetItemsProcessed(boxes);  // items/s = boxes bounded per second
}

// A fixed budget of boxes from the sampled lower bound (tolerance 0: it never stops early):
// items/s = boxes per second, the gap reached as a counter.
void run_boxes_from_lower(benchmark::State& state, const BoundTask& task, CertifyOptions opt, long max_boxes) {
  const double lower = compute_bound(task).value;
  opt.tol = 0;
  opt.max_boxes = max_boxes;
  opt.max_seconds = 1e9;
  long boxes = 0;
  CertifiedBound last;
  for (auto _ : state) {
    last = certify_bound(task, lower, opt);
    boxes += last.boxes;
  }
  state.SetItemsProcessed(boxes);
  state.counters["gap_percent"] = 100 * last.gap;
}

// One bound from the sampled lower bound to the tolerance: its time, boxes and gap.
void run_to_tolerance(benchmark::State& state, const BoundTask& task, const CertifyOptions& opt) {
  const double lower = compute_bound(task).value;
  CertifiedBound last;
  for (auto _ : state) last = certify_bound(task, lower, opt);
  state.counters["boxes"] = static_cast<double>(last.boxes);
  state.counters["gap_percent"] = 100 * last.gap;
}

// The same from the sampled lower bound, so that the boxes near it run the second-order form
// (certify.cpp: the parent's bound within 1.5 times the lower bound, 3 on long chains), against
// the first-order form alone on the same boxes' budget: the cost of a second-order box, as a ratio.
// puma560 (23 box coordinates and 6 of e', more than one second-order form takes): the form over
// each box's 13 coordinates of largest remainder share (second_order_gradients' subset mode),
// 3000 boxes, with the upper bound reached as a counter.
void boxes_per_second_from_lower(benchmark::State& state, const char* name, BoundKind kind, bool second_order,
                                 long max_boxes = 8000) {  // 8000 on paper3dof: past the first few thousand, all above the gate
  const Setup s(name, 0.01);
  CertifyOptions opt;
  opt.second_order = second_order;
  run_boxes_from_lower(state, s.task(kind, LemmaVariant::Split), opt, max_boxes);
}

void time_per_bound(benchmark::State& state, const char* name, BoundKind kind) {
  const Setup s(name, 0.01);
  run_to_tolerance(state, s.task(kind, LemmaVariant::Split), CertifyOptions{});
}

// The tight variant without payload at 50 ms, where its [e; e'] ball is kept whole in N's and M's
// forms once e is split (certify.cpp's joint form, matrix_affine_upper's balls): M to the 1 %
// tolerance (it converges on its margin), N's boxes per second from the lower bound (8000 boxes,
// the gap reached as a counter; the full bound converges in about 34 500 boxes).
void time_per_bound_tight(benchmark::State& state, BoundKind kind) {
  const Setup s("paper3dof", 0.05, false);
  run_to_tolerance(state, s.task(kind, LemmaVariant::Tight), CertifyOptions{});
}
void boxes_per_second_tight(benchmark::State& state, BoundKind kind) {
  const Setup s("paper3dof", 0.05, false);
  run_boxes_from_lower(state, s.task(kind, LemmaVariant::Tight), CertifyOptions{}, 8000);
}

// The paper variant's M over every configuration (one tree of configuration boxes for the 41
// cells at 50 ms, run_torus) to the 1 % tolerance: its boxes are counted per cell bounded.
void time_per_bound_every_configuration(benchmark::State& state, BoundKind kind) {
  const Setup s("paper3dof", 0.05);
  CertifyOptions opt;
  opt.max_boxes = 2000000;
  run_to_tolerance(state, s.task(kind, LemmaVariant::Paper), opt);
}

BENCHMARK_CAPTURE(boxes_per_second, paper3dof_M, "paper3dof", BoundKind::M)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(boxes_per_second, paper3dof_N, "paper3dof", BoundKind::N)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(boxes_per_second_from_lower, paper3dof_N_second_order, "paper3dof", BoundKind::N, true)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(boxes_per_second_from_lower, paper3dof_N_first_order, "paper3dof", BoundKind::N, false)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(boxes_per_second_from_lower, puma560_N_second_order_subset, "puma560", BoundKind::N, true, 3000L)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(boxes_per_second_from_lower, puma560_N_first_order, "puma560", BoundKind::N, false, 3000L)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(boxes_per_second, puma560_M, "puma560", BoundKind::M)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(time_per_bound, paper3dof_M, "paper3dof", BoundKind::M)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(time_per_bound, paper3dof_M_inf, "paper3dof", BoundKind::M_inf)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(time_per_bound, paper3dof_N, "paper3dof", BoundKind::N)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(time_per_bound, paper3dof_N_inf, "paper3dof", BoundKind::N_inf)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(time_per_bound_tight, paper3dof_tight_M_50ms_no_payload, BoundKind::M)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(boxes_per_second_tight, paper3dof_tight_N_50ms_no_payload, BoundKind::N)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(time_per_bound_every_configuration, paper3dof_paper_M_50ms, BoundKind::M)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
