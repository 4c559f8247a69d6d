#pragma once
// The largest value of every quantity that becomes a count (a loop length, a vector size,
// a number of threads). Each is checked where the input is read (exit 2 naming the field
// and the maximum) and again where the count is formed, so no double -> integer
// conversion can overflow and no allocation can exhaust memory. docs/spec.md and
// docs/robustness.md list them; the reasons are in the comments.
#include <string>

namespace cdcsynth::limits {

// Simulation ticks, trajectory.duration / T_alpha: 1e8 ticks at 1 ms is 27.8 h of robot time.
constexpr long kMaxTicks = 100'000'000;
// Held feedforward samples, trajectory.duration / T_beta + 1: the analysis stores D^ and h^
// for each (about 0.6 kB on 7 joints), so 1e6 samples is 0.6 GB.
constexpr long kMaxFeedforwardSamples = 1'000'000;
// RK4 steps per T_alpha (sampling.substeps).
constexpr long kMaxSubsteps = 10'000;
// Evaluations per bound (analysis.budget, --budget, --search-budget): 3/4 of them are
// stored as doubles, so 1e7 is 60 MB per bound and hours of work.
constexpr long kMaxBudget = 10'000'000;
// Worker threads or processes (--threads, --jobs).
constexpr long kMaxThreads = 256;
// Random points of --validate (--samples): each is a full simulation per controller.
constexpr long kMaxSamples = 1'000'000;
// Steps of the lemma's convolution integral: 2000 per radian of the fastest mode of (7),
// up to where its tail is below 1e-10 (src/analysis/lemma.cpp). Bounds the gains' spread.
constexpr long kMaxLemmaSteps = 100'000'000;
// Sweep points (--tbeta FIRST:LAST:STEP).
constexpr long kMaxSweepPoints = 100'000;

}  // namespace cdcsynth::limits

namespace cdcsynth {

/// The count `value` (already divided out, e.g. duration / T_alpha) as an integer after
/// `rounding` ('f' floor, 'c' ceil, 'r' nearest), when it is finite and in [0, max];
/// otherwise InputError(field, "<what> would be <value>, above the maximum <max> ...").
/// The one place where a double becomes a count.
long checked_count(double value, long max, const std::string& field, const std::string& what,
                   char rounding = 'f');

/// Throws InputError(field, "must be an integer in LO..HI, got V") unless lo <= v <= hi.
void check_range(long v, long lo, long hi, const std::string& field);

}  // namespace cdcsynth
