#pragma once
// Progress of long simulations on stderr (issue 13): a run of 10^8 ticks takes minutes, and
// the user must see that it moves and how long it will take (Ctrl-C stops it at once:
// install_signal_cleanup()).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/sim/simulation.hpp"

namespace cdcsynth {

/// Counts ticks from any number of runs and prints "WHAT: P % (D of T ticks), E s, ETA R s"
/// every `period` once the work has taken longer than that; silent for short work. `unit`
/// names what is counted ("ticks", or "runs" for simulate --validate).
class TickProgress {
 public:
  TickProgress(std::ostream& out, std::string what, long total_ticks,
               std::chrono::milliseconds period = std::chrono::seconds(5), std::string unit = "ticks");
  ~TickProgress();  // stops the printer (a line was printed: one last one)
  void add(long ticks) { done_.fetch_add(ticks, std::memory_order_relaxed); }
  long done() const { return done_.load(std::memory_order_relaxed); }

 private:
  void loop();
  std::ostream& out_;
  std::string what_, unit_;
  long total_;
  std::chrono::milliseconds period_;
  std::atomic<long> done_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false, printed_ = false;
  std::chrono::steady_clock::time_point start_;
  std::thread printer_;
};

/// A progress(done, total) callback for work whose total is known only once it starts
/// (`simulate --validate`, `analyze`): the printer starts at the first call, and every call
/// with done > 0 counts one item. Safe to call from any thread; `stop()` (or the destructor)
/// prints the last line.
class LazyProgress {
 public:
  LazyProgress(std::ostream& out, std::string what, std::string unit,
               std::chrono::milliseconds period = std::chrono::seconds(5))
      : out_(out), what_(std::move(what)), unit_(std::move(unit)), period_(period) {}
  void operator()(long done, long total);
  std::function<void(long, long)> callback() { return [this](long d, long t) { (*this)(d, t); }; }
  void stop() { progress_.reset(); }

 private:
  std::ostream& out_;
  std::string what_, unit_;
  std::chrono::milliseconds period_;
  std::once_flag started_;
  std::unique_ptr<TickProgress> progress_;
};

/// A SampleObserver that reports every 1000th tick to a TickProgress and forwards every
/// sample to `next` (a CSV recorder) when given.
class ProgressObserver : public SampleObserver {
 public:
  ProgressObserver(TickProgress& progress, SampleObserver* next = nullptr) : progress_(progress), next_(next) {}
  ~ProgressObserver() override { progress_.add(pending_); }
  void on_sample(const SampleView& v) override {
    if (++pending_ == 1000) progress_.add(pending_), pending_ = 0;
    if (next_) next_->on_sample(v);
  }

 private:
  TickProgress& progress_;
  SampleObserver* next_;
  long pending_ = 0;
};

/// Ticks of one run of the spec: its trajectory's span / T_alpha + 1.
long run_ticks(const Spec& spec);

/// simulate_all() with progress: the same results in the same order, the first failure (in
/// case order) rethrown.
std::vector<RunResult> simulate_with_progress(const Spec& spec, const std::vector<SimulationCase>& cases, int threads,
                                              std::ostream& out);

}  // namespace cdcsynth
