// Instantiates the templated algorithms on the interval scalars (certified bounds), kept
// out of algorithms.cpp so that the double build does not pay for these templates.
#include "cdcsynth/dynamics/interval_algorithms.hpp"

#include "cdcsynth/dynamics/algorithms.hxx"

namespace cdcsynth {

#define CDCSYNTH_INTERVAL_INSTANTIATE(S)                                                      \
  template const VecNT<S>& rnea(const ModelTpl<S>&, DataTpl<S>&, const VecNT<S>&,            \
                                const VecNT<S>&, const VecNT<S>&);                           \
  template const VecNT<S>& bias_torque(const ModelTpl<S>&, DataTpl<S>&, const VecNT<S>&,     \
                                       const VecNT<S>&);                                     \
  template const MatNT<S>& mass_matrix(const ModelTpl<S>&, DataTpl<S>&, const VecNT<S>&);
CDCSYNTH_INTERVAL_INSTANTIATE(Interval)
CDCSYNTH_INTERVAL_INSTANTIATE(FirstOrder<16>)
CDCSYNTH_INTERVAL_INSTANTIATE(FirstOrder<24>)
CDCSYNTH_INTERVAL_INSTANTIATE(FirstOrder<48>)
CDCSYNTH_INTERVAL_INSTANTIATE(FirstOrder<56>)
CDCSYNTH_INTERVAL_INSTANTIATE(SecondOrder<13>)
#undef CDCSYNTH_INTERVAL_INSTANTIATE

}  // namespace cdcsynth
