#pragma once
// compute_lemma (lemma.hpp) keeps its last few results: the constants are a pure function of
// (K_v, K_p, kappa), so a process computes them once per gains. For benchmarks only.

namespace cdcsynth {

/// Forgets the kept results, so that a benchmark times what a fresh process does.
void forget_lemma_results();

}  // namespace cdcsynth
