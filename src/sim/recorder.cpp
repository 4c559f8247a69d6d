#include "cdcsynth/sim/recorder.hpp"

#include <cstdio>

namespace cdcsynth {

CsvRecorder::CsvRecorder(int dof) : n_(dof) {
  out_ << "t_s";
  const char* groups[][2] = {{"q", "rad"},     {"q_des", "rad"},   {"e", "rad"},
                             {"edot", "rad_s"}, {"s", "rad_s"},     {"tau", "Nm"}};
  for (const auto& g : groups)
    for (int i = 1; i <= n_; ++i) out_ << "," << g[0] << i << "_" << g[1];
  out_ << "\n";
  out_.precision(12);
}

void CsvRecorder::on_sample(const SampleView& v) {
  out_ << v.t;
  for (const VecN* x : {&v.y.q, &v.desired.q, &v.e, &v.edot, &v.s, &v.tau})
    for (int i = 0; i < n_; ++i) out_ << "," << (*x)[i];
  out_ << "\n";
}

}  // namespace cdcsynth
