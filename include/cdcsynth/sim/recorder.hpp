#pragma once
// A time-series recorder: one CSV row per tick t_k (t, q, q_d, e, e', s, tau per joint).
#include <sstream>
#include <string>

#include "cdcsynth/sim/simulation.hpp"

namespace cdcsynth {

class CsvRecorder final : public SampleObserver {
 public:
  explicit CsvRecorder(int dof);
  void on_sample(const SampleView& v) override;
  std::string text() const { return out_.str(); }

 private:
  int n_;
  std::ostringstream out_;
};

}  // namespace cdcsynth
