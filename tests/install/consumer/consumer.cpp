// Loads a spec and prints its lemma constants through the installed library.
#include <cstdio>

#include "cdcsynth/analysis/lemma.hpp"
#include "cdcsynth/model/spec.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const cdcsynth::Spec spec = cdcsynth::load_spec(argv[1]);
  const cdcsynth::LemmaConstants L = cdcsynth::compute_lemma(spec.gains.kv, spec.gains.kp, spec.analysis.kappa);
  std::printf("%s: ||A|| = %.6g 1/s, kappa = %.6g 1/s, g = %.6g\n", spec.name.c_str(), L.norm_A, L.kappa, L.g);
  return 0;
}
