// Forward dynamics and RK4 specialised on the joint count (see forward_kernel.hpp).
// Notation as in algorithms.hxx: body i's origin is on joint axis i, the joint turns about
// the body z axis, R_i maps body-i coordinates to the parent's. Here every placement is
// R_i = Rx(alpha_i) Rz(q_i + phi_i) after the frames are re-chosen at construction.
#include "cdcsynth/dynamics/forward_kernel.hpp"

#include <cmath>
#include <string>

#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {
namespace {

// The small helpers below are forced inline: GCC otherwise keeps some of them as calls.
#define CDC_INLINE inline __attribute__((always_inline))
// Loops over the joints are unrolled completely (N <= kMaxDof = 8): with constant indices
// the per-joint arrays live in registers instead of on the stack (measured: the paper3dof
// plant run 5.1 -> 4.6 ms).
#define CDC_UNROLL _Pragma("GCC unroll 8")

struct V3 {
  double x, y, z;
};
CDC_INLINE V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
CDC_INLINE V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
CDC_INLINE V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
CDC_INLINE V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// Symmetric 3x3 matrix by its six entries.
struct Sym3 {
  double xx, yy, zz, xy, xz, yz;
};
CDC_INLINE V3 operator*(const Sym3& I, V3 v) {
  return {I.xx * v.x + I.xy * v.y + I.xz * v.z, I.xy * v.x + I.yy * v.y + I.yz * v.z,
          I.xz * v.x + I.yz * v.y + I.zz * v.z};
}

/// Rotation about z by (c, s): G v and G^T v.
CDC_INLINE V3 rz(double c, double s, V3 v) { return {c * v.x - s * v.y, s * v.x + c * v.y, v.z}; }
CDC_INLINE V3 rz_t(double c, double s, V3 v) { return {c * v.x + s * v.y, c * v.y - s * v.x, v.z}; }
/// Rotation about x by (c, s): G v and G^T v.
CDC_INLINE V3 rx(double c, double s, V3 v) { return {v.x, c * v.y - s * v.z, s * v.y + c * v.z}; }
CDC_INLINE V3 rx_t(double c, double s, V3 v) { return {v.x, c * v.y + s * v.z, c * v.z - s * v.y}; }

/// G A G^T for a rotation G about z by (c, s), A symmetric.
CDC_INLINE Sym3 rz_congruence(double c, double s, const Sym3& A) {
  const double cc = c * c, ss = s * s, cs = c * s;
  return {cc * A.xx - 2 * cs * A.xy + ss * A.yy,
          ss * A.xx + 2 * cs * A.xy + cc * A.yy,
          A.zz,
          cs * (A.xx - A.yy) + (cc - ss) * A.xy,
          c * A.xz - s * A.yz,
          s * A.xz + c * A.yz};
}
/// G A G^T for a rotation G about x by (c, s), A symmetric.
CDC_INLINE Sym3 rx_congruence(double c, double s, const Sym3& A) {
  const double cc = c * c, ss = s * s, cs = c * s;
  return {A.xx,
          cc * A.yy - 2 * cs * A.yz + ss * A.zz,
          ss * A.yy + 2 * cs * A.yz + cc * A.zz,
          c * A.xy - s * A.xz,
          s * A.xy + c * A.xz,
          cs * (A.yy - A.zz) + (cc - ss) * A.yz};
}

V3 v3(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Sym3 sym3(const Mat3& A) {
  return {A(0, 0), A(1, 1), A(2, 2), 0.5 * (A(0, 1) + A(1, 0)), 0.5 * (A(0, 2) + A(2, 0)),
          0.5 * (A(1, 2) + A(2, 1))};
}
Mat3 rot_z(double a) {
  Mat3 R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}
Mat3 rot_x(double a) {
  Mat3 R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}

/// R = Rz(psi) Rx(alpha) Rz(phi) (z-x-z Euler angles). When the z axes are parallel
/// (alpha = 0 or pi) psi is taken as 0.
void zxz(const Mat3& R, double& psi, double& alpha, double& phi) {
  const double sa = std::hypot(R(0, 2), R(1, 2));
  if (sa > 1e-12) {
    psi = std::atan2(R(0, 2), -R(1, 2));
    alpha = std::atan2(sa, R(2, 2));
    phi = std::atan2(R(2, 0), R(2, 1));
  } else if (R(2, 2) > 0) {
    psi = 0, alpha = 0, phi = std::atan2(R(1, 0), R(0, 0));
  } else {
    psi = 0, alpha = M_PI, phi = std::atan2(-R(0, 1), R(0, 0));
  }
  const Mat3 back = rot_z(psi) * rot_x(alpha) * rot_z(phi);
  if (!((back - R).cwiseAbs().maxCoeff() < 1e-9))
    throw NumericalError("forward kernel: a joint placement is not a rotation matrix");
}

}  // namespace

struct ForwardKernel::Impl {
  virtual ~Impl() = default;
  virtual void acceleration(const double* q, const double* qd, const double* tau,
                            double* qdd) const = 0;
  virtual void rk4(double* q, double* qd, const double* tau, double h, int steps) const = 0;
};

namespace {

template <int N>
class KernelN final : public ForwardKernel::Impl {
 public:
  explicit KernelN(const Model& m) {
    // New frame of body i: the old one turned by beta_i about its z (joint) axis. Then
    //   placement_i' = Rz(-beta_{i-1}) placement_i Rz(beta_i),
    // and choosing beta_{i-1} = psi_i of placement_i = Rz(psi_i) Rx(alpha_i) Rz(phi_i)
    // leaves Rx(alpha_i) Rz(phi_i + beta_i): a joint offset phi_i' = phi_i + beta_i.
    // Body 0's placement only enters through gravity, which is rotated in once.
    double beta[N] = {};
    double psi[N] = {}, alpha[N] = {}, phi[N] = {};
    for (int i = 1; i < N; ++i) {
      zxz(m.R_placement[i], psi[i], alpha[i], phi[i]);
      beta[i - 1] = psi[i];
    }
    for (int i = 0; i < N; ++i) {
      const Mat3 Rb = rot_z(beta[i]);  // new body frame -> old
      offset_[i] = i == 0 ? beta[0] : phi[i] + beta[i];
      ca_[i] = std::cos(alpha[i]);
      sa_[i] = std::sin(alpha[i]);
      // alpha = 90 or 180 degrees to 1e-14 rad: their cosine or sine rounds to about 1e-16,
      // not 0, and the exact rotation is used.
      twist_[i] = i == 0 || alpha[i] == 0.0              ? Twist::none
                  : std::abs(alpha[i] - M_PI_2) < 1e-14 ? Twist::plus90
                  : std::abs(alpha[i] - M_PI) < 1e-14   ? Twist::half_turn
                                                        : Twist::general;
      if (twist_[i] == Twist::plus90) ca_[i] = 0.0, sa_[i] = 1.0;
      if (twist_[i] == Twist::half_turn) ca_[i] = -1.0, sa_[i] = 0.0;
      p_[i] = v3(i == 0 ? Vec3(m.p_placement[0]) : Vec3(rot_z(-beta[i - 1]) * m.p_placement[i]));
      mass_[i] = m.mass[i];
      h_[i] = v3(Rb.transpose() * m.first_moment[i]);
      I_[i] = sym3(Rb.transpose() * m.inertia_origin[i] * Rb);
    }
    drive_train_ = m.drive_train;
    for (int i = 0; i < N; ++i)
      armature_[i] = m.armature[i], viscous_[i] = m.viscous[i], coulomb_[i] = m.coulomb[i];
    vs2_ = m.coulomb_velocity * m.coulomb_velocity;
    // Without friction (an armature alone, as Drake's Panda) its terms are zeros: skipping
    // them saves a square root and a division a joint per evaluation (the sums are unchanged:
    // adding 0 * finite is exact).
    friction_ = false;
    for (int i = 0; i < N; ++i) friction_ = friction_ || viscous_[i] != 0.0 || coulomb_[i] != 0.0;
    friction_ = friction_ && drive_train_;
    p1_zero_ = N > 1 && p_[1].x == 0.0 && p_[1].y == 0.0 && p_[1].z == 0.0;
    // R_0 = R_placement_0 Rz(beta_0) Rz(q_0): acc_0 = -R_0^T g = -Rz(q_0 + beta_0)^T g0.
    g0_ = v3(Mat3(m.R_placement[0]).transpose() * m.gravity);
  }

  void acceleration(const double* q, const double* qd, const double* tau,
                    double* qdd) const override {
    Stage st;
    CDC_UNROLL
    for (int i = 0; i < N; ++i) ::sincos(q[i] + offset_[i], &st.s[i], &st.c[i]);
    accelerate(st, qd, tau, qdd);
  }

  void rk4(double* q, double* qd, const double* tau, double h, int steps) const override {
    const double h2 = 0.5 * h, h6 = h / 6.0;
    // Every angle the step needs is q + d with a small d: the stages' (d = h/2 q', h/2 v_2,
    // h v_3) and the next step's (d = its increment). Their sines and cosines follow from
    // those of q by the addition theorem (shifted_trig), so sincos runs once a joint per
    // call, at the first step; each addition rounds to within a few units in the last
    // place, and a call covers one T_alpha (ten steps by default).
    Stage s0, sj;
    double k1[N], k2[N], k3[N], k4[N], v2[N], v3[N], v4[N], d[N], q0[N];
    CDC_UNROLL
    for (int i = 0; i < N; ++i) ::sincos(q[i] + offset_[i], &s0.s[i], &s0.c[i]);
    for (int step = 0; step < steps; ++step) {
      accelerate(s0, qd, tau, k1);
      CDC_UNROLL
      for (int i = 0; i < N; ++i) d[i] = h2 * qd[i], v2[i] = qd[i] + h2 * k1[i];
      shifted_trig(q, s0, d, sj);
      accelerate(sj, v2, tau, k2);
      CDC_UNROLL
      for (int i = 0; i < N; ++i) d[i] = h2 * v2[i], v3[i] = qd[i] + h2 * k2[i];
      shifted_trig(q, s0, d, sj);
      accelerate(sj, v3, tau, k3);
      CDC_UNROLL
      for (int i = 0; i < N; ++i) d[i] = h * v3[i], v4[i] = qd[i] + h * k3[i];
      shifted_trig(q, s0, d, sj);
      accelerate(sj, v4, tau, k4);
      CDC_UNROLL
      for (int i = 0; i < N; ++i) {
        const double qn = q[i] + h6 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        q0[i] = q[i];
        d[i] = qn - q[i];
        q[i] = qn;
        qd[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
      }
      if (step + 1 < steps) shifted_trig(q0, s0, d, s0);  // in place: element by element
    }
  }

 private:
  /// One evaluation of q'': the joint sines and cosines (of q + offset) and, once
  /// prepared, the factors of D(q).
  struct Stage {
    double c[N], s[N];
    double L[N][N], inv[N];
  };

  template <bool P1Zero>
  CDC_INLINE void prepare(Stage& st) const {
    double D[N][N];
    mass_matrix<P1Zero>(st.c, st.s, D);
    factor(D, st.L, st.inv);
  }

  template <bool P1Zero>
  CDC_INLINE void finish(const Stage& st, const double* qd, const double* tau,
                         double* qdd) const {
    double b[N];
    bias<P1Zero>(st.c, st.s, qd, b);
    if (friction_) {  // joint friction, as detail::friction_torque (algorithms.hxx)
      CDC_UNROLL
      for (int i = 0; i < N; ++i)
        b[i] += viscous_[i] * qd[i] + coulomb_[i] * (qd[i] / std::sqrt(qd[i] * qd[i] + vs2_));
    }
    CDC_UNROLL
    for (int i = 0; i < N; ++i) qdd[i] = tau[i] - b[i];
    substitute(st.L, st.inv, qdd);
  }

  /// q'' from the joint sines and cosines (of q + offset), q' and tau. One out-of-line
  /// copy with everything inlined into it measured faster than four inlined into rk4.
  void accelerate(Stage& st, const double* qd, const double* tau, double* qdd) const {
    if (p1_zero_)
      accelerate_t<true>(st, qd, tau, qdd);
    else
      accelerate_t<false>(st, qd, tau, qdd);
  }
  /// P1Zero: body 1's origin is body 0's (the first two joint axes meet there, as for
  /// most arms), so nothing crosses joint 1 by a lever arm: the compiler drops those terms.
  template <bool P1Zero>
  __attribute__((noinline)) void accelerate_t(Stage& st, const double* qd, const double* tau,
                                              double* qdd) const {
    prepare<P1Zero>(st);
    finish<P1Zero>(st, qd, tau, qdd);
  }

  /// cos and sin of (q + offset + d) from those of q + offset: for |d| <= 2^-7 by
  /// cos(a + d) = c0 cos d - s0 sin d, sin(a + d) = s0 cos d + c0 sin d with Taylor
  /// polynomials of cos d and sin d whose first omitted terms, d^8/8! and d^9/9!, are below
  /// 1e-21 and 1e-22 |d|, well under the rounding of the result; otherwise by sincos.
  void shifted_trig(const double* q, const Stage& st0, const double* d, Stage& out) const {
    CDC_UNROLL
    for (int i = 0; i < N; ++i) {
      const double x = d[i];
      if (!(std::abs(x) <= 0.0078125)) {
        ::sincos(q[i] + x + offset_[i], &out.s[i], &out.c[i]);
        continue;
      }
      const double x2 = x * x;
      // 1 - cos d and sin d - d, Horner in d^2.
      const double omc = x2 * (1.0 / 2 - x2 * (1.0 / 24 - x2 * (1.0 / 720)));
      const double sd = x - x * x2 * (1.0 / 6 - x2 * (1.0 / 120 - x2 * (1.0 / 5040)));
      const double c0 = st0.c[i], s0 = st0.s[i];
      out.c[i] = c0 - (c0 * omc + s0 * sd);
      out.s[i] = s0 + (c0 * sd - s0 * omc);
    }
  }

  // The twist Rx(alpha_j) of a joint as a type: down(v) = Rx^T v, up(v) = Rx v,
  // congruence(A) = Rx A Rx^T. The twists DH chains are made of, 0, 90 and 180 degrees
  // (zxz gives alpha in [0, pi]), are index swaps and sign changes; with_twist dispatches
  // once and runs `op` on the right one, so a joint's transforms share one branch.
  struct NoTwist {
    CDC_INLINE V3 down(V3 v) const { return v; }
    CDC_INLINE V3 up(V3 v) const { return v; }
    CDC_INLINE Sym3 congruence(const Sym3& A) const { return A; }
  };
  struct Plus90 {
    CDC_INLINE V3 down(V3 v) const { return {v.x, v.z, -v.y}; }
    CDC_INLINE V3 up(V3 v) const { return {v.x, -v.z, v.y}; }
    CDC_INLINE Sym3 congruence(const Sym3& A) const {
      return {A.xx, A.zz, A.yy, -A.xz, A.xy, -A.yz};
    }
  };
  struct HalfTurn {
    CDC_INLINE V3 down(V3 v) const { return {v.x, -v.y, -v.z}; }
    CDC_INLINE V3 up(V3 v) const { return {v.x, -v.y, -v.z}; }
    CDC_INLINE Sym3 congruence(const Sym3& A) const {
      return {A.xx, A.yy, A.zz, -A.xy, -A.xz, A.yz};
    }
  };
  struct GeneralTwist {
    double c, s;
    CDC_INLINE V3 down(V3 v) const { return rx_t(c, s, v); }
    CDC_INLINE V3 up(V3 v) const { return rx(c, s, v); }
    CDC_INLINE Sym3 congruence(const Sym3& A) const { return rx_congruence(c, s, A); }
  };
  template <class Op>
  CDC_INLINE void with_twist(int j, Op&& op) const {
    switch (twist_[j]) {
      case Twist::none: op(NoTwist{}); break;
      case Twist::plus90: op(Plus90{}); break;
      case Twist::half_turn: op(HalfTurn{}); break;
      default: op(GeneralTwist{ca_[j], sa_[j]});
    }
  }

  /// h(q, q'): Newton-Euler with q'' = 0, the base accelerating at -g. Body 0 turns about
  /// a fixed axis with no angular acceleration, so only the z component of its moment is
  /// needed, and body 1 sees a parent with zero angular acceleration.
  template <bool P1Zero>
  CDC_INLINE void bias(const double* c, const double* s, const double* qd, double* out) const {
    V3 w[N], dw[N], acc[N], f[N], n[N];
    acc[0] = -1.0 * rz_t(c[0], s[0], g0_);
    w[0] = {0, 0, qd[0]};
    // Net force and moment of body i about its origin.
    auto wrench = [&](int i) {
      const V3 hh = h_[i];
      f[i] = mass_[i] * acc[i] + cross(dw[i], hh) + cross(w[i], cross(w[i], hh));
      n[i] = I_[i] * dw[i] + cross(w[i], I_[i] * w[i]) + cross(hh, acc[i]);
    };
    if constexpr (N > 1) {
      // Body 1: its parent has w = (0, 0, qd_0) and no angular acceleration, so
      // wp x (wp x p) = -qd_0^2 (p_x, p_y, 0).
      const V3 p = p_[1];
      const double w2 = qd[0] * qd[0];
      const V3 accp = P1Zero ? acc[0] : acc[0] - V3{w2 * p.x, w2 * p.y, 0.0};
      V3 wr;
      with_twist(1, [&](const auto& T) {
        wr = rz_t(c[1], s[1], T.down(w[0]));
        acc[1] = rz_t(c[1], s[1], T.down(accp));
      });
      dw[1] = {wr.y * qd[1], -wr.x * qd[1], 0.0};
      w[1] = {wr.x, wr.y, wr.z + qd[1]};
      wrench(1);
    }
    CDC_UNROLL
    for (int i = 2; i < N; ++i) {
      const V3 p = p_[i];
      const V3 wp = w[i - 1], dwp = dw[i - 1];
      const V3 accp = acc[i - 1] + cross(dwp, p) + cross(wp, cross(wp, p));
      V3 wr, dwr;
      with_twist(i, [&](const auto& T) {
        wr = rz_t(c[i], s[i], T.down(wp));
        dwr = rz_t(c[i], s[i], T.down(dwp));
        acc[i] = rz_t(c[i], s[i], T.down(accp));
      });
      dw[i] = {dwr.x + wr.y * qd[i], dwr.y - wr.x * qd[i], dwr.z};  // + w x (z qd)
      w[i] = {wr.x, wr.y, wr.z + qd[i]};
      wrench(i);
    }
    // Joint j carries body j's force and moment (everything outboard included) to body j-1.
    CDC_UNROLL
    for (int j = N - 1; j >= 1; --j) {
      out[j] = n[j].z;
      V3 fc, nc;
      with_twist(j, [&](const auto& T) {
        fc = T.up(rz(c[j], s[j], f[j]));
        nc = T.up(rz(c[j], s[j], n[j]));
      });
      if (j > 1) {
        f[j - 1] = f[j - 1] + fc;
        n[j - 1] = n[j - 1] + nc + cross(p_[j], fc);
      } else {
        // Body 0: w x (I w) has no z component for w along z.
        out[0] = h_[0].x * acc[0].y - h_[0].y * acc[0].x + nc.z;
        // N > 1 whenever this runs (j >= 1); the constexpr keeps p_[1] out of KernelN<1>'s code.
        if constexpr (N > 1) {
          if (!P1Zero) out[0] += p_[1].x * fc.y - p_[1].y * fc.x;
        }
      }
    }
    if constexpr (N == 1) out[0] = h_[0].x * acc[0].y - h_[0].y * acc[0].x;
  }

  /// D(q) by the composite-rigid-body algorithm; the composite of body i is moved to its
  /// parent's frame and origin: h' = R h + m p, I' = R I R^T - (p u^T + u p^T) + 2 (p.u) 1
  /// with u = R h + m p / 2 (algorithms.hxx). Of body 0's composite only I_zz is needed.
  template <bool P1Zero>
  CDC_INLINE void mass_matrix(const double* c, const double* s, double (&D)[N][N]) const {
    // In a chain each body has one child, so composite i-1 = body i-1 + composite i moved.
    double mc[N];
    V3 hc[N];
    Sym3 Ic[N];
    mc[N - 1] = mass_[N - 1], hc[N - 1] = h_[N - 1], Ic[N - 1] = I_[N - 1];
    double zz0 = I_[0].zz;  // I_zz of composite 0
    CDC_UNROLL
    for (int i = N - 1; i > 0; --i) {
      const V3 p = p_[i];
      V3 hr;
      Sym3 A;
      with_twist(i, [&](const auto& T) {
        hr = T.up(rz(c[i], s[i], hc[i]));
        A = T.congruence(rz_congruence(c[i], s[i], Ic[i]));
      });
      const V3 u = hr + (0.5 * mc[i]) * p;
      const double pu2 = 2.0 * (p.x * u.x + p.y * u.y + p.z * u.z);
      const Sym3& B = I_[i - 1];
      if (i == 1) {
        zz0 = P1Zero ? B.zz + A.zz : B.zz + (A.zz - 2 * p.z * u.z + pu2);
        break;
      }
      Ic[i - 1] = {B.xx + (A.xx - 2 * p.x * u.x + pu2),
                   B.yy + (A.yy - 2 * p.y * u.y + pu2),
                   B.zz + (A.zz - 2 * p.z * u.z + pu2),
                   B.xy + (A.xy - (p.x * u.y + u.x * p.y)),
                   B.xz + (A.xz - (p.x * u.z + u.x * p.z)),
                   B.yz + (A.yz - (p.y * u.z + u.y * p.z))};
      mc[i - 1] = mass_[i - 1] + mc[i];
      hc[i - 1] = h_[i - 1] + (hr + mc[i] * p);
    }
    // Column i: f = z x h_c, n = I_c z carried inwards joint by joint; D(i, j-1) = n . z
    // in body j-1. All columns cross joint j together (one twist dispatch a joint).
    D[0][0] = zz0;
    V3 f[N], m[N];
    CDC_UNROLL
    for (int i = 1; i < N; ++i) {
      f[i] = {-hc[i].y, hc[i].x, 0.0};
      m[i] = {Ic[i].xz, Ic[i].yz, Ic[i].zz};
      D[i][i] = m[i].z;
    }
    CDC_UNROLL
    for (int j = N - 1; j >= 1; --j) {
      const V3 p = p_[j];
      with_twist(j, [&](const auto& T) {
        CDC_UNROLL
        for (int i = j; i < N; ++i) {
          if (P1Zero && j == 1) {
            m[i] = T.up(rz(c[j], s[j], m[i]));
          } else {
            f[i] = T.up(rz(c[j], s[j], f[i]));
            m[i] = T.up(rz(c[j], s[j], m[i])) + cross(p, f[i]);
          }
          D[i][j - 1] = m[i].z;  // lower triangle: all the factorisation reads
        }
      });
    }
    if (drive_train_) {  // the rotors' reflected inertia: D's diagonal only
      CDC_UNROLL
      for (int i = 0; i < N; ++i) D[i][i] += armature_[i];
    }
  }

  /// D = L diag(d) L^T (unit lower L); inv = 1 / d.
  CDC_INLINE static void factor(const double (&D)[N][N], double (&L)[N][N], double (&inv)[N]) {
    double d[N], W[N];  // W = row j of L times diag(d)
    CDC_UNROLL
    for (int j = 0; j < N; ++j) {
      double dj = D[j][j];
      CDC_UNROLL
      for (int k = 0; k < j; ++k) {
        W[k] = L[j][k] * d[k];
        dj -= L[j][k] * W[k];
      }
      if (!(dj > 0.0))
        throw NumericalError("forward dynamics: the mass matrix D(q) is not positive definite");
      d[j] = dj;
      inv[j] = 1.0 / dj;
      CDC_UNROLL
      for (int i = j + 1; i < N; ++i) {
        double x = D[i][j];
        CDC_UNROLL
        for (int k = 0; k < j; ++k) x -= L[i][k] * W[k];
        L[i][j] = x * inv[j];
      }
    }
  }

  /// b <- D^-1 b from the factors.
  CDC_INLINE static void substitute(const double (&L)[N][N], const double (&inv)[N], double* b) {
    CDC_UNROLL
    for (int i = 0; i < N; ++i)
      CDC_UNROLL
      for (int k = 0; k < i; ++k) b[i] -= L[i][k] * b[k];
    CDC_UNROLL
    for (int i = 0; i < N; ++i) b[i] *= inv[i];
    CDC_UNROLL
    for (int i = N - 1; i >= 0; --i)
      CDC_UNROLL
      for (int k = i + 1; k < N; ++k) b[i] -= L[k][i] * b[k];
  }

  double offset_[N], ca_[N], sa_[N], mass_[N];
  bool drive_train_ = false, friction_ = false;
  double armature_[N], viscous_[N], coulomb_[N], vs2_ = 0.0;
  enum class Twist : unsigned char { none, plus90, half_turn, general };
  bool p1_zero_ = false;
  Twist twist_[N];
  V3 p_[N], h_[N], g0_;
  Sym3 I_[N];
};

template <int N>
std::unique_ptr<const ForwardKernel::Impl> make(const Model& m) {
  if constexpr (N > kMaxDof) {
    throw InputError("links", "a chain of 1 to " + std::to_string(kMaxDof) +
                                  " revolute joints is supported");
  } else {
    if (m.n == N) return std::make_unique<KernelN<N>>(m);
    return make<N + 1>(m);
  }
}

}  // namespace

ForwardKernel::ForwardKernel(const Model& model) : n_(model.n), impl_(make<1>(model)) {}
ForwardKernel::~ForwardKernel() = default;

void ForwardKernel::acceleration(const double* q, const double* qd, const double* tau,
                                 double* qdd) const {
  impl_->acceleration(q, qd, tau, qdd);
}

void ForwardKernel::rk4(double* q, double* qd, const double* tau, double h, int steps) const {
  impl_->rk4(q, qd, tau, h, steps);
}

}  // namespace cdcsynth
