// The engine is one implementation templated on the scalar: instantiate it on a forward-
// mode dual number and check the derivative of RNEA against central finite differences
// of the double instantiation, and the values against double.
#include <gtest/gtest.h>

#include <cmath>

#include "cdcsynth/dynamics/algorithms.hxx"
#include "cdcsynth/model/spec.hpp"
#include "test_util.hpp"

namespace dual {

struct Dual {
  double v = 0, d = 0;  // value and derivative
  Dual() = default;
  Dual(double x) : v(x) {}  // NOLINT: implicit, like a real number
  Dual(double x, double dx) : v(x), d(dx) {}
  Dual& operator+=(const Dual& o) { v += o.v; d += o.d; return *this; }
  Dual& operator-=(const Dual& o) { v -= o.v; d -= o.d; return *this; }
  Dual& operator*=(const Dual& o) { d = d * o.v + v * o.d; v *= o.v; return *this; }
  Dual& operator/=(const Dual& o) { d = (d * o.v - v * o.d) / (o.v * o.v); v /= o.v; return *this; }
};
inline Dual operator+(Dual a, const Dual& b) { return a += b; }
inline Dual operator-(Dual a, const Dual& b) { return a -= b; }
inline Dual operator*(Dual a, const Dual& b) { return a *= b; }
inline Dual operator/(Dual a, const Dual& b) { return a /= b; }
inline Dual operator-(const Dual& a) { return {-a.v, -a.d}; }
inline bool operator<(const Dual& a, const Dual& b) { return a.v < b.v; }
inline bool operator>(const Dual& a, const Dual& b) { return a.v > b.v; }
inline bool operator==(const Dual& a, const Dual& b) { return a.v == b.v; }
inline bool operator!=(const Dual& a, const Dual& b) { return a.v != b.v; }
inline Dual sin(const Dual& a) { return {std::sin(a.v), std::cos(a.v) * a.d}; }
inline Dual cos(const Dual& a) { return {std::cos(a.v), -std::sin(a.v) * a.d}; }
inline Dual sqrt(const Dual& a) { const double r = std::sqrt(a.v); return {r, a.d / (2 * r)}; }
inline Dual abs(const Dual& a) { return a.v < 0 ? -a : a; }

}  // namespace dual

namespace Eigen {
template <>
struct NumTraits<dual::Dual> : NumTraits<double> {
  using Real = dual::Dual;
  using NonInteger = dual::Dual;
  using Nested = dual::Dual;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 2,
         AddCost = 2, MulCost = 4 };
};
}  // namespace Eigen

namespace {

using cdcsynth::VecN;
using dual::Dual;

TEST(Autodiff, RneaOnDualNumbersMatchesDoubleAndFiniteDifferences) {
  const cdcsynth::Spec s = cdcsynth::load_spec(cdcsynth::test::source_path("specs/puma560.yaml"));
  const cdcsynth::Model model = cdcsynth::build_model(s.robot);
  const cdcsynth::ModelTpl<Dual> dmodel = model.cast<Dual>();
  cdcsynth::Data data(6);
  cdcsynth::DataTpl<Dual> ddata(6);
  VecN q(6), v(6), a(6);
  q << 0.3, -0.7, 1.1, 0.4, -0.2, 0.9;
  v << 0.5, -0.4, 0.3, 1.0, -0.8, 0.2;
  a << 1.0, 0.5, -0.3, 0.2, 0.7, -1.1;
  for (int j = 0; j < 6; ++j) {  // d tau / d q_j
    cdcsynth::VecNT<Dual> dq(6), dv(6), da(6);
    for (int i = 0; i < 6; ++i) {
      dq[i] = Dual(q[i], i == j ? 1.0 : 0.0);
      dv[i] = v[i];
      da[i] = a[i];
    }
    const cdcsynth::VecNT<Dual> tau = cdcsynth::rnea(dmodel, ddata, dq, dv, da);
    const VecN ref = cdcsynth::rnea(model, data, q, v, a);
    const double h = 1e-6;
    VecN qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    const VecN tp = cdcsynth::rnea(model, data, qp, v, a);
    const VecN tm = cdcsynth::rnea(model, data, qm, v, a);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(tau[i].v, ref[i], 1e-12);
      EXPECT_NEAR(tau[i].d, (tp[i] - tm[i]) / (2 * h), 1e-6) << "d tau_" << i << " / d q_" << j;
    }
  }
}

}  // namespace
