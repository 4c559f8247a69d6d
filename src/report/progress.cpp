#include "cdcsynth/report/progress.hpp"

#include <cmath>
#include <cstdio>
#include <optional>

#include "cdcsynth/control/trajectory.hpp"
#include "cdcsynth/io/parallel.hpp"

namespace cdcsynth {

TickProgress::TickProgress(std::ostream& out, std::string what, long total_ticks, std::chrono::milliseconds period,
                           std::string unit)
    : out_(out), what_(std::move(what)), unit_(std::move(unit)), total_(std::max(1L, total_ticks)), period_(period),
      start_(std::chrono::steady_clock::now()), printer_([this] { loop(); }) {}

TickProgress::~TickProgress() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  printer_.join();
}

void TickProgress::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, period_, [this] { return stop_; });
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (stop_ && !printed_) break;
    const long done = std::min(done_.load(std::memory_order_relaxed), total_);
    const double rate = done / std::max(elapsed, 1e-9);
    char line[200];
    std::snprintf(line, sizeof line, "%s: %.0f %% (%ld of %ld %s), %.0f s, ETA %.0f s (Ctrl-C stops)",
                  what_.c_str(), 100.0 * done / total_, done, total_, unit_.c_str(), elapsed,
                  rate > 0 ? (total_ - done) / rate : NAN);
    out_ << line << "\n" << std::flush;
    printed_ = true;
  }
}

void LazyProgress::operator()(long done, long total) {
  std::call_once(started_, [&] { progress_ = std::make_unique<TickProgress>(out_, what_, total, period_, unit_); });
  if (done > 0) progress_->add(1);
}

long run_ticks(const Spec& spec) {
  // A csv trajectory's span is the file's, not the spec's duration key.
  const double duration = make_trajectory(spec.trajectory, spec.dof())->duration();
  return std::lround(duration / spec.sampling.talpha) + 1;
}

std::vector<RunResult> simulate_with_progress(const Spec& spec, const std::vector<SimulationCase>& cases, int threads,
                                              std::ostream& out) {
  const long per_run = run_ticks(spec);
  const RunInputs run = run_inputs(spec);
  TickProgress progress(out, "simulate", per_run * static_cast<long>(cases.size()));
  std::vector<std::optional<RunResult>> results(cases.size());
  // The one thread pool: every case runs, the failure of the lowest index is rethrown.
  parallel_for(cases.size(), threads, [&](size_t i) {
    ProgressObserver observer(progress);
    results[i] = simulate(run, cases[i], &observer);
  });
  std::vector<RunResult> runs;
  for (std::optional<RunResult>& r : results) runs.push_back(std::move(*r));
  return runs;
}

}  // namespace cdcsynth
